# Input devices turned into one 6-dof command stream. Knows nothing of the GUI.
add_library(pacstudio_devices keyboard_jog.cpp)
add_library(pacstudio::devices ALIAS pacstudio_devices)
target_include_directories(pacstudio_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pacstudio_devices PUBLIC Eigen3::Eigen)
pacstudio_target_warnings(pacstudio_devices)
