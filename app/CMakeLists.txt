# The pacstudio executable: the command line and the wiring of threads. Thin.
add_executable(pacstudio main.cpp render_verb.cpp bench_verb.cpp inspect_verb.cpp rollout_verb.cpp export_verb.cpp export_policy_verb.cpp dataset_verbs.cpp teleop_verb.cpp learn_verbs.cpp bound_verb.cpp posterior_verbs.cpp plan_verb.cpp pipeline_verb.cpp mpi_job.cpp)
target_link_libraries(pacstudio PRIVATE pacstudio::core pacstudio::datasets pacstudio::ui pacstudio::devices pacstudio::learn CLI11::CLI11
                                        nlohmann_json::nlohmann_json MPI::MPI_CXX)
pacstudio_target_warnings(pacstudio)
pacstudio_executable_defaults(pacstudio)
