find_package(GTest REQUIRED)
include(GoogleTest)

# Tests of exorehab::core: link the core only, proving it needs nothing else.
file(GLOB EXOREHAB_CORE_TESTS CONFIGURE_DEPENDS core/*_test.cpp)
foreach(src ${EXOREHAB_CORE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE exorehab_core GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  exorehab_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# Tests of model, gait, sim, io and the command line.
file(GLOB EXOREHAB_FULL_TESTS CONFIGURE_DEPENDS full/*_test.cpp)
foreach(src ${EXOREHAB_FULL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE exorehab_full GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  exorehab_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# Shell-level tests (CLI, consumer project); each script is one ctest.
file(GLOB EXOREHAB_SCRIPT_TESTS CONFIGURE_DEPENDS scripts/*.sh)
foreach(script ${EXOREHAB_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME script_${name} COMMAND bash ${script})
  set_tests_properties(script_${name} PROPERTIES ENVIRONMENT
    "EXOREHAB_BIN=$<TARGET_FILE:exorehab>;EXOREHAB_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXOREHAB_BUILD_DIR=${PROJECT_BINARY_DIR}")
  set_tests_properties(script_${name} PROPERTIES SKIP_RETURN_CODE 77) # what cannot run here
endforeach()
# Sanitized: Mesa's OpenGL (OSMesa, and the GLX driver it loads and unloads) keeps allocations
# to the process's end that LeakSanitizer reports without a frame of ours (an unloaded module):
# leaks are not checked in the two tests that render; every memory error still is.
if(EXOREHAB_SANITIZE)
  foreach(name render_video view_live)
    if(TEST script_${name})
      set_property(TEST script_${name} APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
    endif()
  endforeach()
endif()

# The Ipopt baseline's own test needs the baseline library.
if(TARGET exorehab_baseline AND TARGET ipopt_baseline_test)
  target_link_libraries(ipopt_baseline_test PRIVATE exorehab_baseline)
  target_compile_definitions(ipopt_baseline_test PRIVATE EXOREHAB_HAVE_IPOPT=1)
endif()

# The Python module's tests (tests/python, pytest) and its examples (examples/python), against
# the built module and the exorehab command they are compared with.
if(TARGET exorehab_python AND TARGET exorehab)
  add_test(NAME python_module
    COMMAND ${EXOREHAB_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:exorehab_python>;PYTHONDONTWRITEBYTECODE=1;EXOREHAB_BIN=$<TARGET_FILE:exorehab>;EXOREHAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # A sanitized module loads into an unsanitized Python: ASan's runtime must come first in the
  # process, with the C++ runtime right after it (ASan's exception interceptor looks for
  # __cxa_throw when it starts, before Python loads any C++); Python's own allocations at exit
  # are not ours to report (leaks off there only).
  if(EXOREHAB_SANITIZE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
      OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so.6
      OUTPUT_VARIABLE cxx_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    set_property(TEST python_module APPEND PROPERTY ENVIRONMENT
      "LD_PRELOAD=${asan_runtime}:${cxx_runtime}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()
