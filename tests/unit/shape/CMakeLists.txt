find_package(PNG REQUIRED)
grainlab_add_test(NAME shape_tests
  SOURCES geometry_test.cpp segment_test.cpp pipeline_test.cpp png_variants_test.cpp
  LIBS grainlab::shape PNG::PNG)
# Not a test: writes synthetic grain images (for trying the command and timing it, docs/shape.md).
add_executable(shape_make_grains make_grains.cpp)
target_link_libraries(shape_make_grains PRIVATE grainlab_flags grainlab::shape)
add_test(NAME shape_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:grainlab>
         $<TARGET_FILE:shape_make_grains>)
set_tests_properties(shape_cli PROPERTIES LABELS unit)
# Not a test: prints the beta accuracy table of docs/shape.md.
add_executable(shape_beta_accuracy beta_accuracy.cpp)
target_link_libraries(shape_beta_accuracy PRIVATE grainlab_flags grainlab::shape)
