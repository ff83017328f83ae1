find_package(Catch2 2.13 REQUIRED)
include(Catch)
file(GLOB LIFTOFF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cpp)
add_executable(liftoff_tests ${LIFTOFF_TEST_SOURCES})
target_link_libraries(liftoff_tests PRIVATE liftoff::core Catch2::Catch2WithMain)
# The kernels' own tests (test_exact_steps.cpp) include the internal headers.
target_include_directories(liftoff_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(liftoff_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
catch_discover_tests(liftoff_tests)
