cmake_minimum_required(VERSION 3.22)
project(pacstudio VERSION 0.1.0 LANGUAGES CXX)

# Release with debug info unless the user picks a build type.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PACSTUDIO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PACSTUDIO_BUILD_UI "Build the desktop studio (GLFW + Dear ImGui)" ON)

include(cmake/PacstudioWarnings.cmake)

# Sanitizers for every target of ours (scripts/test --sanitize builds with
# "address,undefined" in its own folder). The libraries from Debian are not
# instrumented; their own leaks are suppressed in tests/sanitizers/lsan.supp.
set(PACSTUDIO_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (empty: none)")
if(PACSTUDIO_SANITIZE)
  add_compile_options(-fsanitize=${PACSTUDIO_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${PACSTUDIO_SANITIZE})
  # The suppressions, as a C string for sanitizer_defaults.cpp.
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/tests/sanitizers/lsan.supp" _supp REGEX "^[^#]")
  set(_inc "")
  foreach(_line IN LISTS _supp)
    string(APPEND _inc "\"${_line}\\n\"\n")
  endforeach()
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/sanitizers/lsan_supp.inc" "${_inc}")
  set_property(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS tests/sanitizers/lsan.supp)
endif()
# libFuzzer targets (scripts/fuzz): clang only; our code gets the fuzzer's
# coverage instrumentation, the targets link libFuzzer's main.
option(PACSTUDIO_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(PACSTUDIO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PACSTUDIO_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# Every executable of ours: pacstudio_executable_defaults(TARGET).
function(pacstudio_executable_defaults target)
  if(PACSTUDIO_SANITIZE)
    target_sources(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests/sanitizers/sanitizer_defaults.cpp")
    target_include_directories(${target} PRIVATE "${PROJECT_BINARY_DIR}/sanitizers")
  endif()
endfunction()

# Every dependency comes from a Debian package, through find_package or pkg-config.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
# HDF5's C library (serial) for the demonstration datasets.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
# HACD (approximate convex decomposition) ships with Bullet's extras, without a pkg-config file.
find_path(HACD_INCLUDE_DIR hacdHACD.h PATH_SUFFIXES bullet/HACD REQUIRED)
find_library(HACD_LIBRARY NAMES HACD REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(assimp 5 REQUIRED)
# OpenMPI, for the rollouts across machines (train-posterior --mpi, bound --mpi); only the app links it.
# Its C API, from C++ (the deprecated C++ bindings skipped).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
if(PACSTUDIO_BUILD_UI)
  find_package(glfw3 3.3 REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
endif()

# Where the binaries find shaders, scene configs and robots at run time.
set(PACSTUDIO_ASSET_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

add_subdirectory(core)
add_subdirectory(datasets)
add_subdirectory(devices)
add_subdirectory(core/learn)
if(PACSTUDIO_BUILD_UI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(PACSTUDIO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PACSTUDIO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Install (docs/INSTALL.md): the binary, the assets where it finds them from
# its own location (PREFIX/share/pacstudio/assets, core/util/assets.h), the
# docs, a desktop file and an icon. CPack makes a .deb of the same files,
# its dependencies the run-time packages dpkg-shlibdeps finds for the binary.
include(GNUInstallDirs)
install(TARGETS pacstudio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pacstudio/assets)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES app/desktop/pacstudio.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES app/desktop/pacstudio.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME pacstudio)
set(CPACK_PACKAGE_VENDOR "the pacstudio authors")
set(CPACK_PACKAGE_CONTACT "the pacstudio authors <pacstudio@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "imitation learning with PAC-Bayes generalization guarantees: a studio and a command line")
set(CPACK_PACKAGE_INSTALL_DIRECTORY pacstudio)
set(CPACK_RESOURCE_FILE_LICENSE "${CMAKE_CURRENT_SOURCE_DIR}/LICENSE")
set(CPACK_STRIP_FILES ON)  # the debug information stays in the build
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "spacenavd, xvfb")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
