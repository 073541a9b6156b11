cmake_minimum_required(VERSION 3.25)
project(exorehab VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the planner's timing goals are stated for optimised code.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EXOREHAB_WERROR "Treat warnings of the project's own code as errors" OFF)
option(EXOREHAB_BUILD_TESTS "Build the unit tests" ON)
option(EXOREHAB_BUILD_BENCH "Build the benchmarks (needs Ipopt, Google Benchmark)" ON)
option(EXOREHAB_BUILD_APPS "Build the exorehab command (needs CLI11, nlohmann-json, yaml-cpp, MuJoCo)" ON)
option(EXOREHAB_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(EXOREHAB_BUILD_PYTHON
  "Build the Python module exorehab when pybind11 is found (pybind11-dev, python3-dev)" ON)
set(EXOREHAB_PYTHON /usr/bin/python3 CACHE FILEPATH
  "The Python the module is built for and its tests run with (Debian's, with numpy)")
option(EXOREHAB_SANITIZE "Build everything under AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# make test-sanitize: every target, tests and the exorehab command included, so that the script
# tests run the sanitized binary too. Undefined behaviour aborts instead of printing and going on.
# -g1 (line tables): enough for the sanitizers' reports to name file and line, at a lower
# compile and link cost than RelWithDebInfo's full -g.
if(EXOREHAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Warnings.cmake)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---------------------------------------------------------------------------
# exorehab::core — lip, planning, guide, control. Eigen only: it must drop into
# a robot's real-time controller without simulator or I/O libraries.
file(GLOB EXOREHAB_CORE_SOURCES CONFIGURE_DEPENDS
  src/lip/*.cpp src/planning/*.cpp src/guide/*.cpp src/control/*.cpp)
add_library(exorehab_core ${EXOREHAB_CORE_SOURCES})
add_library(exorehab::core ALIAS exorehab_core)
set_target_properties(exorehab_core PROPERTIES EXPORT_NAME core OUTPUT_NAME exorehab_core)
target_include_directories(exorehab_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(exorehab_core PUBLIC Eigen3::Eigen)
target_compile_features(exorehab_core PUBLIC cxx_std_20)
# A sanitized static library needs the sanitizers' runtimes wherever it is linked, the installed
# package's consumers included.
if(EXOREHAB_SANITIZE)
  target_link_options(exorehab_core INTERFACE -fsanitize=address,undefined)
endif()
exorehab_set_warnings(exorehab_core)

# ---------------------------------------------------------------------------
# Everything outside the real-time core: common (the atomic file writer and the YAML table engine,
# which include no other module), model (MuJoCo), gait, sim, io, campaign.
if(EXOREHAB_BUILD_APPS OR EXOREHAB_BUILD_TESTS OR EXOREHAB_BUILD_FUZZ)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(yaml-cpp REQUIRED)
  find_package(mujoco REQUIRED)
  file(GLOB EXOREHAB_FULL_SOURCES CONFIGURE_DEPENDS
    src/common/*.cpp src/model/*.cpp src/gait/*.cpp src/sim/*.cpp src/io/*.cpp src/campaign/*.cpp)
  list(APPEND EXOREHAB_FULL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cmake/empty.cpp)
  add_library(exorehab_full ${EXOREHAB_FULL_SOURCES})
  add_library(exorehab::full ALIAS exorehab_full)
  target_link_libraries(exorehab_full PUBLIC exorehab_core nlohmann_json::nlohmann_json
    yaml-cpp mujoco::mujoco)
  # src/ for the private headers shared inside the full library (io/yaml_tree.hpp, the former
  # name of exorehab/common/yaml_tree.hpp).
  target_include_directories(exorehab_full PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_definitions(exorehab_full PUBLIC
    EXOREHAB_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  exorehab_set_warnings(exorehab_full)
endif()

# ---------------------------------------------------------------------------
# exorehab_render: videos and the live view of walks (MuJoCo's renderer in an OSMesa context or a
# GLFW window, ffmpeg). Kept apart from the core and the real-time path: only the command uses it.
if(EXOREHAB_BUILD_APPS OR EXOREHAB_BUILD_TESTS)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  find_package(glfw3 3.3 REQUIRED)
  file(GLOB EXOREHAB_RENDER_SOURCES CONFIGURE_DEPENDS src/render/*.cpp)
  add_library(exorehab_render ${EXOREHAB_RENDER_SOURCES})
  target_link_libraries(exorehab_render PUBLIC exorehab_full PRIVATE PkgConfig::OSMESA glfw)
  exorehab_set_warnings(exorehab_render)
endif()

# Ipopt: only for the comparison baseline of `exorehab bench plan`.
if(EXOREHAB_BUILD_BENCH)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
  find_package(benchmark REQUIRED)
  file(GLOB EXOREHAB_BASELINE_SOURCES CONFIGURE_DEPENDS bench/baseline/*.cpp)
  # An interface stub keeps the build configurable before the baseline has sources.
  list(APPEND EXOREHAB_BASELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cmake/empty.cpp)
  add_library(exorehab_baseline ${EXOREHAB_BASELINE_SOURCES})
  target_include_directories(exorehab_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  target_link_libraries(exorehab_baseline PUBLIC exorehab_core PkgConfig::IPOPT)
  exorehab_set_warnings(exorehab_baseline)
endif()

if(EXOREHAB_BUILD_APPS)
  file(GLOB EXOREHAB_APP_SOURCES CONFIGURE_DEPENDS apps/*.cpp)
  add_executable(exorehab ${EXOREHAB_APP_SOURCES})
  target_link_libraries(exorehab PRIVATE exorehab_full exorehab_render CLI11::CLI11)
  if(EXOREHAB_BUILD_BENCH)
    target_link_libraries(exorehab PRIVATE exorehab_baseline)
    target_compile_definitions(exorehab PRIVATE EXOREHAB_HAVE_IPOPT=1)
  endif()
  # The version `exorehab report` prints (python/report.py adds the source tree's commit).
  target_compile_definitions(exorehab PRIVATE EXOREHAB_VERSION="${PROJECT_VERSION}")
  exorehab_set_warnings(exorehab)
endif()

# The Python module (bindings/python): built when pybind11 is there, for EXOREHAB_PYTHON.
if(EXOREHAB_BUILD_PYTHON AND TARGET exorehab_full)
  set(PYTHON_EXECUTABLE ${EXOREHAB_PYTHON})
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    add_subdirectory(bindings/python)
  else()
    message(STATUS "pybind11 not found (Debian: pybind11-dev): the Python module is not built")
  endif()
endif()

if(EXOREHAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(EXOREHAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(EXOREHAB_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---------------------------------------------------------------------------
# Install exorehab::core with a CMake package config for find_package(exorehab).
install(TARGETS exorehab_core EXPORT exorehabTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/exorehab/lip include/exorehab/planning include/exorehab/guide
  include/exorehab/detail
  include/exorehab/control DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/exorehab)
install(EXPORT exorehabTargets NAMESPACE exorehab::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/exorehab)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/exorehabConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/exorehabConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/exorehab)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/exorehabConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/exorehabConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/exorehabConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/exorehab)
