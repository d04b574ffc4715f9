# The cVAE prior (libtorch, CPU): the only target that links torch. Its
# headers are torch-free; it learns from datasets, so it sits above them.
find_package(Torch REQUIRED)
add_library(pacstudio_learn cvae.cpp rollout_pool.cpp posterior.cpp)
add_library(pacstudio::learn ALIAS pacstudio_learn)
target_include_directories(pacstudio_learn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pacstudio_learn PUBLIC pacstudio::core nlohmann_json::nlohmann_json PRIVATE pacstudio::datasets ${TORCH_LIBRARIES})
pacstudio_target_warnings(pacstudio_learn)
