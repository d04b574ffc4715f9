#include "core/util/json_read.h"

#include <fstream>

#include "core/util/error.h"

namespace pac {

nlohmann::json ReadJsonFile(const std::filesystem::path& file, const std::string& who, const std::string& missing) {
  std::ifstream in(file);
  if (!in) throw InputError(who + ": " + file.string() + " is missing" + (missing.empty() ? "" : " " + missing));
  try {
    nlohmann::json j;
    in >> j;
    return j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(who + ": " + file.string() + " does not parse: " + e.what());
  }
}

}  // namespace pac
