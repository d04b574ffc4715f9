#pragma once
// Reading numbers out of a file's JSON safely. nlohmann's get<int>() of a
// float converts it with undefined behaviour when it is out of range (the
// certificate fuzzer sent 1.8e22 for a seed): an integer field must hold an
// integer of its type's range, or the read throws json::type_error, which
// every reader of ours turns into an error naming its file.
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

namespace pac {

template <class T>
T AsInteger(const nlohmann::json& v, const std::string& what) {
  static_assert(std::numeric_limits<T>::is_integer);
  const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                    : v.is_number_integer() ? std::numeric_limits<T>::is_signed || v.get<std::int64_t>() >= 0
                                            : false;
  if (!fits || (v.is_number_integer() && !v.is_number_unsigned() && std::numeric_limits<T>::is_signed &&
                (v.get<std::int64_t>() < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                 v.get<std::int64_t>() > static_cast<std::int64_t>(std::numeric_limits<T>::max())))) {
    throw nlohmann::json::type_error::create(302, what + " must be an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                                                      std::to_string(std::numeric_limits<T>::max()) + "], not " + v.dump(),
                                             nullptr);
  }
  return v.get<T>();
}

// The integer field `key` of object `j` (json::out_of_range if it is missing).
template <class T>
T IntegerAt(const nlohmann::json& j, const char* key) {
  return AsInteger<T>(j.at(key), std::string("'") + key + "'");
}

// A whole JSON file. Throws InputError "WHO: FILE is missing MISSING" or
// "WHO: FILE does not parse: ...". `missing` says why a file may be absent
// (the report's: "(its pipeline stage has not finished)").
nlohmann::json ReadJsonFile(const std::filesystem::path& file, const std::string& who, const std::string& missing = "");

}  // namespace pac
