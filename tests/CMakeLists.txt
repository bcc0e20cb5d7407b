include(GoogleTest)

# grainlab_add_test(NAME <name> SOURCES ... LIBS ... [LABELS ...])
# A GoogleTest executable whose cases ctest discovers; label "long" keeps it out of CI.
function(grainlab_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE grainlab_flags ${T_LIBS} GTest::gtest_main GTest::gmock)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${T_NAME} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit/core)
add_subdirectory(unit/analysis)
add_subdirectory(unit/labdata)
add_subdirectory(unit/dem)
add_subdirectory(unit/plot)
