cmake_minimum_required(VERSION 3.18)
project(liftoff VERSION 0.1.0 DESCRIPTION "Hybrid dynamics of a simple jumping robot" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LIFTOFF_BUILD_TESTS "Build the Catch2 test suite" ${PROJECT_IS_TOP_LEVEL})
option(LIFTOFF_BUILD_BENCH "Build the benchmark binary" ${PROJECT_IS_TOP_LEVEL})
option(LIFTOFF_BUILD_PYTHON "Build the pybind11 extension module" OFF)
set(LIFTOFF_SANITIZE "" CACHE STRING "Build with -fsanitize=<list>, e.g. address,undefined or thread")
option(LIFTOFF_BUILD_FUZZ "Build the libFuzzer target fuzz/fuzz_simulate (needs clang)" OFF)

if(LIFTOFF_SANITIZE)
  # Applied to everything this project builds (core, tests, bench) so reports point at our code.
  add_compile_options(-fsanitize=${LIFTOFF_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=${LIFTOFF_SANITIZE})
endif()

if(LIFTOFF_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LIFTOFF_BUILD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation for everything built here; only the fuzz target links libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# CVODE everywhere, and ARKODE's explicit Runge-Kutta on a substrate's non-stiff phases (never
# CVODES: it must not be linked with CVODE).
find_package(SUNDIALS 6 REQUIRED CONFIG COMPONENTS arkode cvode nvecserial)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

add_library(liftoff_core
  src/model/actuation.cpp
  src/model/check.cpp
  src/model/harmonics.cpp
  src/model/model.cpp
  src/model/ppoly.cpp
  src/model/robot.cpp
  src/model/substrate.cpp
  src/model/waveform.cpp
  src/cvode/cvode_solver.cpp
  src/exact/exact_power.cpp
  src/exact/exact_segments.cpp
  src/exact/exact_solver.cpp
  src/exact/exact_wave.cpp
  src/exact/exact_wave_harmonics.cpp
  src/exact/exact_wave_ppoly.cpp
  src/simulate/limits.cpp
  src/simulate/motor.cpp
  src/simulate/recorder.cpp
  src/simulate/result.cpp
  src/simulate/simulate.cpp
  src/substrate/compliant.cpp
  src/substrate/granular.cpp
  src/substrate/granular_foot.cpp
  src/substrate/registry.cpp
  src/substrate/substrate_solver.cpp
  src/sweep/batch.cpp
  src/sweep/min_amplitude.cpp
  src/sweep/sweep.cpp
)
add_library(liftoff::core ALIAS liftoff_core)
set_target_properties(liftoff_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_compile_features(liftoff_core PUBLIC cxx_std_17)
target_include_directories(liftoff_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
# SUNDIALS and Eigen are implementation details: nothing public includes them.
target_link_libraries(liftoff_core
  PRIVATE SUNDIALS::arkode SUNDIALS::cvode SUNDIALS::nvecserial Eigen3::Eigen
  PUBLIC Threads::Threads)
# -fno-math-errno: nothing here reads errno, and without it sqrt is a library call and sin, cos
# and exp cannot be shared between expressions (results are unchanged: it only drops errno).
# -fno-semantic-interposition: the library's own functions are not replaced at load time, so the
# compiler may inline them into each other although the code is position independent.
# -fno-tree-slp-vectorize: GCC's straight-line vectorizer paired doubles passed in two registers
# (a State's x and v) by storing both and reloading them as one, a store-forwarding stall at the
# entry of every recorder call; the solver's pairs are written out (exact_math.hpp's V2).
target_compile_options(liftoff_core PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -fno-math-errno -fno-semantic-interposition -fno-tree-slp-vectorize>)

if(LIFTOFF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LIFTOFF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LIFTOFF_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(LIFTOFF_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# An installable package: find_package(liftoff) gives liftoff::core.
if(NOT SKBUILD)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS liftoff_core EXPORT liftoffTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/liftoff DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT liftoffTargets NAMESPACE liftoff:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/liftoff)
  configure_package_config_file(cmake/liftoffConfig.cmake.in
    ${PROJECT_BINARY_DIR}/liftoffConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/liftoff)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/liftoffConfigVersion.cmake COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/liftoffConfig.cmake ${PROJECT_BINARY_DIR}/liftoffConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/liftoff)
endif()
