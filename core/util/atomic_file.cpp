#include "core/util/atomic_file.h"

#include <fstream>
#include <stdexcept>

namespace pac {

void WriteFileAtomically(const std::filesystem::path& file, const std::function<void(const std::filesystem::path&)>& write) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  write(tmp);
  std::filesystem::rename(tmp, file);
}

void WriteTextAtomically(const std::filesystem::path& file, const std::string& text) {
  WriteFileAtomically(file, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  });
}

void WriteJsonAtomically(const std::filesystem::path& file, const nlohmann::json& j, int indent) {
  WriteTextAtomically(file, j.dump(indent) + "\n");
}

}  // namespace pac
