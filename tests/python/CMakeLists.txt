# The Python module's tests (unittest, Debian's /usr/bin/python3 with the build's module on
# PYTHONPATH): one ctest test per file, label "python". They compare the module with the CLI
# (GRAINLAB_CLI) on the same small inputs, so each takes seconds.
if(TARGET grainlab_python AND TARGET grainlab)
  foreach(area study errors world specimen_analysis interrupt examples)
    add_test(NAME python.${area} COMMAND ${GRAINLAB_PYTHON_EXECUTABLE} -m unittest -v test_${area}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(python.${area} PROPERTIES LABELS python TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${GRAINLAB_PYTHON_PATH};PYTHONDONTWRITEBYTECODE=1;GRAINLAB_CLI=$<TARGET_FILE:grainlab>;GRAINLAB_SOURCE=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
