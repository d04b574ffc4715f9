#pragma once
// The software's version, from one place: the project() line of the top
// CMakeLists.txt. Datasets, certificates and `pacstudio --version` name it.
namespace pac {

const char* SoftwareVersion();  // e.g. "0.1.0"

}  // namespace pac
