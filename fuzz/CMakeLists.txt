# libFuzzer target over simulate() and run_sweep(); built only with LIFTOFF_BUILD_FUZZ=ON and clang.
# The core is compiled with -fsanitize=fuzzer-no-link (coverage) by the top-level file; add
# LIFTOFF_SANITIZE=address,undefined for the sanitizers. run.sh test runs it for about 60 s.
add_executable(fuzz_simulate fuzz_simulate.cpp)
target_link_libraries(fuzz_simulate PRIVATE liftoff::core)
target_compile_options(fuzz_simulate PRIVATE -fsanitize=fuzzer -Wall -Wextra)
target_link_options(fuzz_simulate PRIVATE -fsanitize=fuzzer)
