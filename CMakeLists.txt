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
# Dear ImGui draws the report's figures offscreen in every build (a static
# library: nothing of it is needed at run time); GLFW only for the studio.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
if(PACSTUDIO_BUILD_UI)
  find_package(glfw3 3.3 REQUIRED)
endif()

include(GNUInstallDirs)
# The layers a CMake package exports (find_package(pacstudio), docs/INSTALL.md):
# in the build tree their headers are the checkout's, once installed
# PREFIX/include/pacstudio (so "core/pacbayes/bounds.h" names the same file).
function(pacstudio_library_headers target)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/pacstudio>)
endfunction()

# Where the binaries find shaders, scene configs and robots at run time.
set(PACSTUDIO_ASSET_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

add_subdirectory(core)
add_subdirectory(datasets)
add_subdirectory(devices)
add_subdirectory(core/learn)
add_subdirectory(ui)  # the figures always, the studio with PACSTUDIO_BUILD_UI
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
# Two components: Runtime (the pacstudio package) and Development (the
# static libraries, headers and CMake package: pacstudio-dev).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME Runtime)
install(TARGETS pacstudio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pacstudio/assets)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES app/desktop/pacstudio.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES app/desktop/pacstudio.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)

# The CMake package (Development): the layers as imported targets
# pacstudio::core, ::datasets, ::devices and ::learn, static libraries with
# their headers under PREFIX/include/pacstudio; pacstudioConfig.cmake finds
# the Debian packages they link. The studio and the figures are the
# program's, not a library's, and are not exported.
foreach(_layer core datasets devices learn)
  set_target_properties(pacstudio_${_layer} PROPERTIES EXPORT_NAME ${_layer})
endforeach()
install(TARGETS pacstudio_core pacstudio_datasets pacstudio_devices pacstudio_learn EXPORT pacstudioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development)
# Installed without their debug information (330 MB of the 340; it stays in
# the build), as CPack strips the binary.
foreach(_layer core datasets devices learn)
  install(CODE "execute_process(COMMAND \"${CMAKE_STRIP}\" --strip-debug \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/libpacstudio_${_layer}.a\" COMMAND_ERROR_IS_FATAL ANY)"
          COMPONENT Development)
endforeach()
foreach(_dir core datasets devices)
  install(DIRECTORY ${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pacstudio/${_dir} COMPONENT Development
          FILES_MATCHING PATTERN "*.h")
endforeach()
include(CMakePackageConfigHelpers)
set(_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/pacstudio)
install(EXPORT pacstudioTargets NAMESPACE pacstudio:: DESTINATION ${_cmakedir} COMPONENT Development)
configure_package_config_file(cmake/pacstudioConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/pacstudioConfig.cmake
                              INSTALL_DESTINATION ${_cmakedir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pacstudioConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pacstudioConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/pacstudioConfigVersion.cmake
        DESTINATION ${_cmakedir} COMPONENT Development)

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
# One .deb per component: pacstudio (the program) and pacstudio-dev (the
# CMake package), which needs the -dev packages its static libraries link.
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL Runtime Development)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME pacstudio)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME pacstudio-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "pacstudio (= ${PROJECT_VERSION}), cmake, pkg-config, libeigen3-dev, nlohmann-json3-dev, libbullet-dev, libbullet-extras-dev, libepoxy-dev, libegl-dev, liburdfdom-dev, libassimp-dev, libhdf5-dev, libopencv-dev, libtorch-dev, libspnav-dev, libx11-dev")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "the pacstudio program: the studio and the command line")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION "pacstudio's layers as a CMake package: bounds, tasks, datasets, the prior")
include(CPack)
