# Input devices turned into one 6-dof command stream. Knows nothing of the GUI.
# libspnav (Debian's libspnav-dev) is a static library built with X11 support.
find_path(SPNAV_INCLUDE_DIR spnav.h REQUIRED)
find_library(SPNAV_LIBRARY NAMES spnav REQUIRED)
find_package(X11 REQUIRED)
add_library(pacstudio_devices keyboard_jog.cpp spacemouse.cpp gamepad.cpp)
add_library(pacstudio::devices ALIAS pacstudio_devices)
pacstudio_library_headers(pacstudio_devices)
target_include_directories(pacstudio_devices PRIVATE ${SPNAV_INCLUDE_DIR})
target_link_libraries(pacstudio_devices PUBLIC Eigen3::Eigen PRIVATE pacstudio::core nlohmann_json::nlohmann_json ${SPNAV_LIBRARY} X11::X11 m)
pacstudio_target_warnings(pacstudio_devices)
