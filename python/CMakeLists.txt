# The Python package: landscape/_landscape (pybind11) next to python/landscape/*.py in
# ${CMAKE_BINARY_DIR}/python, so that PYTHONPATH=build/python imports it.
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_landscape src/bindings.cpp)
target_link_libraries(_landscape PRIVATE landscape_slam landscape_warnings)
set(LANDSCAPE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/landscape)
set_target_properties(_landscape PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${LANDSCAPE_PYTHON_DIR})
add_custom_command(TARGET _landscape POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/landscape/__init__.py
          ${LANDSCAPE_PYTHON_DIR}/__init__.py)
if(LANDSCAPE_PYTHON_INSTALL_DIR)  # set by setup.py (pip install)
  install(TARGETS _landscape LIBRARY DESTINATION ${LANDSCAPE_PYTHON_INSTALL_DIR})
endif()
