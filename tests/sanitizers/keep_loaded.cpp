// Preloaded (LD_PRELOAD) into the MPI tests' processes of the sanitizer build,
// never into a user's run: dlclose does nothing, so OpenMPI's plugins
// (mca_*.so) stay mapped until the process exits. Those plugins keep memory
// to the end; once MPI_Finalize has unloaded them, LeakSanitizer sees that
// memory as allocated by "<unknown module>", which no suppression can name.
// Loaded to the end, it is reported as mca_*'s and suppressed by library in
// lsan.supp, as in every other run. (Mesa's driver has the same problem and
// the window tests preload it instead: tests/CMakeLists.txt.)
extern "C" int dlclose(void* handle) noexcept {
  (void)handle;
  return 0;
}
