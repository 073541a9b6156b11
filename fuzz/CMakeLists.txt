# libFuzzer targets: build with clang (make fuzz).
add_executable(fuzz_planner fuzz_planner.cpp)
target_compile_options(fuzz_planner PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_planner PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_planner PRIVATE exorehab_core)
