# Google Benchmark micro-benchmarks; `exorehab bench ...` holds the experiment tables.
file(GLOB EXOREHAB_MICRO_BENCH CONFIGURE_DEPENDS micro/*.cpp)
if(EXOREHAB_MICRO_BENCH)
  add_executable(exorehab_micro_bench ${EXOREHAB_MICRO_BENCH})
  target_link_libraries(exorehab_micro_bench PRIVATE exorehab_core benchmark::benchmark
    benchmark::benchmark_main)
  exorehab_set_warnings(exorehab_micro_bench)
endif()
