grainlab_add_test(NAME config_tests SOURCES config_test.cpp LIBS grainlab::config)
if(TARGET grainlab)
  add_test(NAME ConfigCli.BinaryConfigIsExit2
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:grainlab>)
  set_tests_properties(ConfigCli.BinaryConfigIsExit2 PROPERTIES LABELS unit)
endif()
