# A program of your own that uses the installed liftoff C++ core.
#
#   cmake --install build/cpp --prefix "$PWD/build/install"          # once, from the liftoff build
#   cmake -S examples/cpp -B build/examples-cpp -G Ninja -DCMAKE_PREFIX_PATH="$PWD/build/install"
#   cmake --build build/examples-cpp
#   build/examples-cpp/liftoff_showcase --out out/examples
cmake_minimum_required(VERSION 3.18)
project(liftoff_example_cpp LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The installed package: liftoffConfig.cmake finds its own dependencies and defines liftoff::core.
find_package(liftoff REQUIRED)

add_executable(liftoff_showcase main.cpp)
# Linking liftoff::core brings its include directory, C++17 and the libraries it needs.
target_link_libraries(liftoff_showcase PRIVATE liftoff::core)
