#include "core/util/version.h"

#include <elf.h>
#include <link.h>

#include <cstdio>
#include <cstring>

namespace pac {

const char* SoftwareVersion() { return PACSTUDIO_VERSION; }

namespace {

// The GNU build ID note of the first object dl_iterate_phdr reports, the
// program itself, as hex into `data` (a std::string*).
int ReadBuildId(struct dl_phdr_info* info, std::size_t /*size*/, void* data) {
  auto* out = static_cast<std::string*>(data);
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_NOTE) continue;
    const auto* p = reinterpret_cast<const unsigned char*>(info->dlpi_addr + ph.p_vaddr);
    const unsigned char* end = p + ph.p_memsz;
    while (p + sizeof(ElfW(Nhdr)) <= end) {
      const auto* note = reinterpret_cast<const ElfW(Nhdr)*>(p);
      const unsigned char* name = p + sizeof(ElfW(Nhdr));
      const unsigned char* desc = name + ((note->n_namesz + 3u) & ~3u);
      if (desc + note->n_descsz > end) break;
      if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 && std::memcmp(name, "GNU", 4) == 0) {
        char hex[3];
        for (unsigned k = 0; k < note->n_descsz; ++k) {
          std::snprintf(hex, sizeof hex, "%02x", desc[k]);
          *out += hex;
        }
        return 1;
      }
      p = desc + ((note->n_descsz + 3u) & ~3u);
    }
  }
  return 1;  // only the program itself, not the libraries after it
}

}  // namespace

const std::string& BuildId() {
  static const std::string id = [] {
    std::string s;
    dl_iterate_phdr(ReadBuildId, &s);
    return s;
  }();
  return id;
}

}  // namespace pac
