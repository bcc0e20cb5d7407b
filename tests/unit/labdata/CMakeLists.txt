grainlab_add_test(NAME labdata_tests SOURCES labdata_test.cpp LIBS grainlab::labdata)
# The analyze command end to end on the shipped examples (exit codes are part of the contract).
if(TARGET grainlab)
  add_test(NAME cli_analyze_gdslab_example
           COMMAND grainlab analyze ${PROJECT_SOURCE_DIR}/examples/lab/synthetic_gdslab.csv
                   --index ${PROJECT_SOURCE_DIR}/examples/lab/table1.csv)
  set_tests_properties(cli_analyze_gdslab_example PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "CIUC.*found.*1\\.53.*glass_balls.*R² = 0\\.98")
  add_test(NAME cli_analyze_bad_stage_is_exit_2
           COMMAND sh -c "$<TARGET_FILE:grainlab> analyze ${PROJECT_SOURCE_DIR}/examples/lab/synthetic_gdslab.csv --stage 9; test $? -eq 2")
  set_tests_properties(cli_analyze_bad_stage_is_exit_2 PROPERTIES LABELS unit)
endif()
target_compile_definitions(labdata_tests PRIVATE GRAINLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET grainlab)
  add_test(NAME LabCli.HeaderUnitsAndExitCodes
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:grainlab> ${PROJECT_SOURCE_DIR})
  set_tests_properties(LabCli.HeaderUnitsAndExitCodes PROPERTIES LABELS unit)
endif()
