#pragma once
// The software's version, from one place: the project() line of the top
// CMakeLists.txt. Datasets, certificates and `pacstudio --version` name it.
#include <string>

namespace pac {

const char* SoftwareVersion();  // e.g. "0.1.0"

// The running program's GNU build ID (the linker's hash of the binary), as
// lowercase hex; empty when it was linked without one. Unlike the version,
// it differs between two builds of different code: what a cache of results
// the program computed (the report's samples figures) is keyed on.
const std::string& BuildId();

}  // namespace pac
