add_executable(liftoff_bench bench_main.cpp)
target_link_libraries(liftoff_bench PRIVATE liftoff::core)

# ARKODE's ERKStep against CVODE on the three substrates (docs/arkode.md): a measurement tool.
# ARKODE is linked here only, never into the core library.
find_package(SUNDIALS 6 REQUIRED CONFIG COMPONENTS arkode cvode nvecserial)
add_executable(liftoff_bench_arkode bench_arkode.cpp)
target_link_libraries(liftoff_bench_arkode PRIVATE liftoff::core SUNDIALS::arkode SUNDIALS::cvode SUNDIALS::nvecserial)
target_compile_options(liftoff_bench_arkode PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
