# libFuzzer targets: build with clang (make fuzz), in their own build directory.
# The libraries get the fuzzer's coverage instrumentation and the sanitizers too, so that the
# fuzzer is guided by the branches of the solver and of the readers, not only of the harness;
# UB aborts.
set(EXOREHAB_FUZZ_SANITIZERS address,undefined)
set(EXOREHAB_FUZZ_INSTRUMENTED exorehab_core)
if(TARGET exorehab_full)
  list(APPEND EXOREHAB_FUZZ_INSTRUMENTED exorehab_full)
endif()
foreach(library ${EXOREHAB_FUZZ_INSTRUMENTED})
  target_compile_options(${library} PRIVATE
    -fsanitize=fuzzer-no-link,${EXOREHAB_FUZZ_SANITIZERS} -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)
endforeach()

# One executable per reader: fuzz_NAME.cpp, linked with `library`.
function(exorehab_add_fuzzer name library)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${EXOREHAB_FUZZ_SANITIZERS}
    -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${EXOREHAB_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${name} PRIVATE ${library})
  exorehab_set_warnings(fuzz_${name})
endfunction()

exorehab_add_fuzzer(planner exorehab_core)
# The readers of outside input (README, "Bad input"): they live in the full library.
if(TARGET exorehab_full)
  foreach(reader plan_line controller_yaml simulator_yaml model_yaml gait_yaml campaign_spec
      pace set)
    exorehab_add_fuzzer(${reader} exorehab_full)
  endforeach()
endif()
