grainlab_add_module(NAME labdata
  SOURCES table.cpp lab_csv.cpp gdslab.cpp history.cpp index_table.cpp analyze_run.cpp
  PUBLIC_DEPS grainlab::analysis grainlab::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
