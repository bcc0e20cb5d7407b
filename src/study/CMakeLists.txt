grainlab_add_module(NAME study
  SOURCES runner.cpp test_summary.cpp study.cpp distributed.cpp sweep.cpp interrupt.cpp specimen_state.cpp csl_runs.cpp prepare.cpp
  PUBLIC_DEPS grainlab::analysis grainlab::packing grainlab::triaxial grainlab::grading grainlab::config grainlab::schema nlohmann_json::nlohmann_json
  PRIVATE_DEPS grainlab::io grainlab::control grainlab::packing grainlab::analysis grainlab::labdata grainlab::report grainlab::plot)
# The index library (study/specimen_state.hpp): index records shipped with the source tree.
target_compile_definitions(grainlab_study PRIVATE GRAINLAB_INDEX_LIBRARY="${PROJECT_SOURCE_DIR}/data/index-library")
