# A project outside exorehab that uses its real-time core, as a robot controller would:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<exorehab install prefix>
cmake_minimum_required(VERSION 3.25)
project(exorehab_consumer LANGUAGES CXX)

find_package(exorehab 0.1 REQUIRED)

add_executable(app main.cpp)
target_link_libraries(app PRIVATE exorehab::core)

# Optional: a source that includes every installed header (written by
# tests/scripts/consumer_project.sh), proving each one compiles with exorehab::core alone.
set(EXOREHAB_CONSUMER_HEADER_CHECK "" CACHE FILEPATH "source including every installed header")
if(EXOREHAB_CONSUMER_HEADER_CHECK)
  add_library(header_check OBJECT ${EXOREHAB_CONSUMER_HEADER_CHECK})
  target_link_libraries(header_check PRIVATE exorehab::core)
endif()
