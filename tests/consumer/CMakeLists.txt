# A project of a lab's own that uses pacstudio's CMake package: configured
# against an installed prefix (tests/install.sh), never against the checkout.
cmake_minimum_required(VERSION 3.22)
project(pacstudio_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(pacstudio 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pacstudio::core)
