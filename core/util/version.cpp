#include "core/util/version.h"

namespace pac {

const char* SoftwareVersion() { return PACSTUDIO_VERSION; }

}  // namespace pac
