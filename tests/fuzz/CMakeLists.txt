# libFuzzer targets for every kind of file a user brings (scripts/fuzz builds
# and runs them): a clang build with -DPACSTUDIO_FUZZ=ON, AddressSanitizer and
# UndefinedBehaviorSanitizer on. Seed corpora: tests/fuzz/corpus/TARGET/.
function(pacstudio_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  pacstudio_executable_defaults(${name})
  pacstudio_target_warnings(${name})
endfunction()

pacstudio_fuzzer(fuzz_urdf LIBS pacstudio::core)
pacstudio_fuzzer(fuzz_mesh LIBS pacstudio::core)
pacstudio_fuzzer(fuzz_scene LIBS pacstudio::core)
pacstudio_fuzzer(fuzz_nav_room LIBS pacstudio::core)
pacstudio_fuzzer(fuzz_spacemouse_config LIBS pacstudio::devices pacstudio::core)
pacstudio_fuzzer(fuzz_spnav_stream LIBS pacstudio::devices pacstudio::core)
pacstudio_fuzzer(fuzz_posterior LIBS pacstudio::core)
pacstudio_fuzzer(fuzz_certificate LIBS pacstudio::core)
pacstudio_fuzzer(fuzz_dataset LIBS pacstudio::datasets pacstudio::core)
