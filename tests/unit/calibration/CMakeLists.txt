grainlab_add_test(NAME calibration_tests SOURCES misfit_test.cpp optimiser_test.cpp config_test.cpp
                  LIBS grainlab::calibration grainlab::triaxial grainlab::config)
target_compile_definitions(calibration_tests PRIVATE GRAINLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The CI twin test: a 200-sphere specimen, μ fitted alone (about a minute on 2 cores).
grainlab_add_test(NAME calibration_twin_tests SOURCES twin_test.cpp LIBS grainlab::calibration grainlab::triaxial grainlab::config)
# The full twin test (μ and k_n): a few minutes.
grainlab_add_test(NAME calibration_long_tests SOURCES twin_long_test.cpp
                  LIBS grainlab::calibration grainlab::triaxial grainlab::config LABELS long)
if(TARGET grainlab)
  add_test(NAME CalibrateCli.BadInput COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:grainlab>)
  set_tests_properties(CalibrateCli.BadInput PROPERTIES LABELS unit)
endif()
