// Linked into every executable of a sanitizer build (PACSTUDIO_SANITIZE), so
// that a binary run by hand behaves as it does under ctest: a finding ends the
// process with its own exit code, 86 (one code for all three sanitizers: the
// exit code is a flag they share in one process, so the last to set it would
// win; a UBSan-only 87 was measured to relabel leaks), never 1, which the tests expect from a
// refused input; and the leaks of the uninstrumented Debian libraries are
// suppressed, each named in lsan.supp (CMake makes lsan_supp.inc from it).
// Environment variables still override.

extern "C" {

const char* __asan_default_options() {
  return "exitcode=86:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=0:"
         "check_initialization_order=1:allocator_may_return_null=0";
}

const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

const char* __lsan_default_suppressions() {
  return
#include "lsan_supp.inc"
      ;
}

}  // extern "C"
