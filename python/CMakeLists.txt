# The Python module: hrcsim/_hrcsim (pybind11) beside the pure-Python package, assembled in
# build/python so that PYTHONPATH=build/python python3 -c "import hrcsim" works.
# NO_EXTRAS: no link-time optimisation (it doubles the link time for no measurable gain here).
# The computing libraries' objects first, so their copies of shared templates are the ones kept.
pybind11_add_module(_hrcsim NO_EXTRAS bindings.cpp ${hrcsim_computing_objects})
target_link_libraries(_hrcsim PRIVATE hrcsim::jobs)
set(HRCSIM_PYTHON_PACKAGE ${CMAKE_CURRENT_BINARY_DIR}/hrcsim)
set_target_properties(_hrcsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HRCSIM_PYTHON_PACKAGE})
# The pure-Python files are copied next to the extension whenever they change.
file(GLOB HRCSIM_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hrcsim/*)
foreach(source ${HRCSIM_PYTHON_SOURCES})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${HRCSIM_PYTHON_PACKAGE}/${name} COPYONLY)
endforeach()
