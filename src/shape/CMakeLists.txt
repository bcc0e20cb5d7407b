find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
grainlab_add_module(NAME shape
  SOURCES image.cpp segment.cpp geometry.cpp analysis.cpp report.cpp
  PUBLIC_DEPS grainlab::core grainlab::plot nlohmann_json::nlohmann_json
  PRIVATE_DEPS PNG::PNG JPEG::JPEG)
