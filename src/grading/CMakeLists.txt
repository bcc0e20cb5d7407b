grainlab_add_module(NAME grading SOURCES grading.cpp sampler.cpp mix_sheet.cpp PUBLIC_DEPS grainlab::core nlohmann_json::nlohmann_json)
