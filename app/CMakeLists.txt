# The pacstudio executable: the command line and the wiring of threads. Thin.
# The verbs are compiled once; main.cpp and render_verb.cpp (the only files
# that know whether the studio and its GLFW window exist) per executable.
add_library(pacstudio_verbs OBJECT bench_verb.cpp inspect_verb.cpp rollout_verb.cpp export_verb.cpp export_policy_verb.cpp
                                   dataset_verbs.cpp teleop_verb.cpp learn_verbs.cpp bound_verb.cpp posterior_verbs.cpp
                                   plan_verb.cpp pipeline_verb.cpp results_verb.cpp mpi_job.cpp)
target_link_libraries(pacstudio_verbs PUBLIC pacstudio::core pacstudio::datasets pacstudio::figures pacstudio::devices
                                             pacstudio::learn CLI11::CLI11 nlohmann_json::nlohmann_json MPI::MPI_CXX)
pacstudio_target_warnings(pacstudio_verbs)

# pacstudio_app(TARGET STUDIO): the executable, with the studio (1: the gui
# verb, --gfx window) or without it (0: every other verb, figures offscreen
# through EGL, no GLFW linked).
function(pacstudio_app target studio)
  add_executable(${target} main.cpp render_verb.cpp)
  target_compile_definitions(${target} PRIVATE PACSTUDIO_WITH_STUDIO=${studio})
  target_link_libraries(${target} PRIVATE pacstudio_verbs)
  if(studio)
    target_link_libraries(${target} PRIVATE pacstudio::ui)
  endif()
  pacstudio_target_warnings(${target})
  pacstudio_executable_defaults(${target})
endfunction()

if(PACSTUDIO_BUILD_UI)
  pacstudio_app(pacstudio 1)
  # The headless build's executable, built beside the studio's so that the
  # tests (and CI) check it without a second build tree: the same sources and
  # link set that -DPACSTUDIO_BUILD_UI=OFF gives `pacstudio`.
  if(PACSTUDIO_BUILD_TESTS)
    pacstudio_app(pacstudio_headless 0)
  endif()
else()
  pacstudio_app(pacstudio 0)
endif()
