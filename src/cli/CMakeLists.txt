add_executable(grainlab main.cpp cmd_demo.cpp cmd_bench.cpp cmd_grading.cpp cmd_shape.cpp cmd_prepare.cpp cmd_calibrate.cpp)
target_link_libraries(grainlab PRIVATE grainlab_flags grainlab::core grainlab::dem grainlab::control grainlab::packing grainlab::grading grainlab::plot grainlab::shape grainlab::config
                      CLI11::CLI11 nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_sources(grainlab PRIVATE cmd_analyze.cpp cmd_report.cpp)
target_sources(grainlab PRIVATE cmd_triaxial.cpp cmd_study.cpp)
target_link_libraries(grainlab PRIVATE grainlab::study grainlab::io grainlab::config grainlab::schema)
target_link_libraries(grainlab PRIVATE grainlab::analysis grainlab::labdata grainlab::report grainlab::calibration grainlab::campaign)
# The README set-up leaves the tool at build/grainlab.
set_target_properties(grainlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
