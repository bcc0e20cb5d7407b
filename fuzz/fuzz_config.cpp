// libFuzzer target: the study/specimen TOML config reader (src/config): parse, typed getters,
// unknown-key check, an override taken from the input's first line, and the resolved TOML.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto cfg = grainlab::config::Config::parse(text, "fuzz.toml");
  if (!cfg) return 0;
  const auto nl = text.find('\n');
  (void)cfg->apply_override(text.substr(0, nl == std::string_view::npos ? text.size() : nl));
  (void)cfg->number("specimen.e0", 0.66, {});
  (void)cfg->integer("specimen.spheres", 100, {});
  (void)cfg->string("test.type", "CIUC");
  (void)cfg->numbers("specimen.box_mm", {12, 12, 12}, {});
  (void)cfg->check_unknown();
  (void)cfg->resolved_toml();
  return 0;
}
