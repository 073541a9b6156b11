# libFuzzer targets: build with clang (make fuzz), in their own build directory.
# The planner sources get the fuzzer's coverage instrumentation and the sanitizers too, so
# that the fuzzer is guided by the branches of the solver, not only of the harness; UB aborts.
set(EXOREHAB_FUZZ_SANITIZERS address,undefined)
target_compile_options(exorehab_core PRIVATE -fsanitize=fuzzer-no-link,${EXOREHAB_FUZZ_SANITIZERS}
  -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

add_executable(fuzz_planner fuzz_planner.cpp)
target_compile_options(fuzz_planner PRIVATE -fsanitize=fuzzer,${EXOREHAB_FUZZ_SANITIZERS}
  -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
target_link_options(fuzz_planner PRIVATE -fsanitize=fuzzer,${EXOREHAB_FUZZ_SANITIZERS})
target_link_libraries(fuzz_planner PRIVATE exorehab_core)
exorehab_set_warnings(fuzz_planner)
