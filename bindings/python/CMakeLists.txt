# The Python module `exorehab` for Debian's /usr/bin/python3 (pybind11-dev, python3-dev,
# python3-numpy), built into ${CMAKE_BINARY_DIR}/python: PYTHONPATH=build/python.
file(GLOB EXOREHAB_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no link-time optimisation of the whole static library at every link.
pybind11_add_module(exorehab_python MODULE NO_EXTRAS ${EXOREHAB_PYTHON_SOURCES})
set_target_properties(exorehab_python PROPERTIES OUTPUT_NAME exorehab
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(exorehab_python PRIVATE exorehab_full)
target_compile_definitions(exorehab_python PRIVATE EXOREHAB_VERSION="${PROJECT_VERSION}")
exorehab_set_warnings(exorehab_python)
