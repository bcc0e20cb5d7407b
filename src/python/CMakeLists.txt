# The Python module `grainlab` (issue 24): a pybind11 extension, grainlab._grainlab, built from
# the same static libraries as the CLI, plus the pure-Python package around it
# (grainlab/__init__.py). Both land in <build>/python/grainlab, so that
#     PYTHONPATH=build/python /usr/bin/python3 -c "import grainlab"
# works straight after the build. Built for Debian's /usr/bin/python3 (configure with
# -DPython_EXECUTABLE=/usr/bin/python3, as scripts/setup.sh does): the apt NumPy is its.
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation of the module (its own code is thin; the work is in the
# static libraries, already optimised), which keeps its link short on a 2-core machine.

pybind11_add_module(grainlab_python MODULE NO_EXTRAS
  module.cpp common.cpp study.cpp specimen.cpp world.cpp analysis.cpp grading.cpp shape.cpp)
target_link_libraries(grainlab_python PRIVATE grainlab_flags
  grainlab::study grainlab::io grainlab::config grainlab::schema grainlab::packing grainlab::control
  grainlab::dem grainlab::analysis grainlab::labdata grainlab::report grainlab::grading grainlab::shape
  nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
set(GRAINLAB_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/grainlab)
set_target_properties(grainlab_python PROPERTIES OUTPUT_NAME _grainlab LIBRARY_OUTPUT_DIRECTORY ${GRAINLAB_PYTHON_DIR})
# The pure-Python layer is copied next to the extension at every build (the source is the one to edit).
add_custom_command(TARGET grainlab_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/grainlab/__init__.py
          ${GRAINLAB_PYTHON_DIR}/__init__.py)
# For tests/python: the interpreter and the folder to put on PYTHONPATH.
set(GRAINLAB_PYTHON_PATH ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(GRAINLAB_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
