grainlab_add_test(NAME grading_tests SOURCES grading_test.cpp sampler_test.cpp mix_sheet_test.cpp
                  LIBS grainlab::grading)
target_compile_definitions(grading_tests PRIVATE
  GRAINLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRAINLAB_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
if(TARGET grainlab)
  add_test(NAME GradingCli.EndToEnd
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:grainlab> ${PROJECT_SOURCE_DIR})
  set_tests_properties(GradingCli.EndToEnd PROPERTIES LABELS unit)
endif()
