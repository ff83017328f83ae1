add_executable(liftoff_bench bench_main.cpp)
target_link_libraries(liftoff_bench PRIVATE liftoff::core)
