# The cVAE prior (libtorch, CPU): the only target that links torch. Its
# headers are torch-free; it learns from demos in memory (core/tasks/episode.h)
# and depends on core and torch only.
find_package(Torch REQUIRED)
add_library(pacstudio_learn cvae.cpp rollout_pool.cpp posterior.cpp takeover.cpp)
add_library(pacstudio::learn ALIAS pacstudio_learn)
pacstudio_library_headers(pacstudio_learn)
target_link_libraries(pacstudio_learn PUBLIC pacstudio::core nlohmann_json::nlohmann_json PRIVATE ${TORCH_LIBRARIES})
pacstudio_target_warnings(pacstudio_learn)
# clang 14 cannot compile libtorch 1.13's headers as C++20 against
# libstdc++ 12 (std::vector<c10::IValue> of an incomplete type, in the
# constexpr vector of C++20); the one file that includes them is C++17 there.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set_source_files_properties(cvae.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
endif()
