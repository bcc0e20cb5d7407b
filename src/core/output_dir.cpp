#include "core/output_dir.hpp"

#include <fstream>
#include <system_error>

namespace grainlab {
namespace fs = std::filesystem;

Expected<fs::path> prepare_output_dir(const fs::path& dir, const std::vector<std::string>& files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return make_error("cannot create output folder '{}': {}", dir.string(), ec.message());
  for (const auto& f : files) {
    if (fs::exists(dir / f))
      return make_error("'{}' already exists: grainlab never overwrites results; choose another -o DIR",
                        (dir / f).string());
  }
  return dir;
}

fs::path unused_path(const fs::path& base) {
  if (!fs::exists(base)) return base;
  for (int k = 2;; ++k) {
    fs::path p = base;
    p += "-" + std::to_string(k);
    if (!fs::exists(p)) return p;
  }
}

Expected<void> write_text_file_atomic(const fs::path& path, const std::string& text) {
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return make_error("cannot write '{}'", tmp.string());
    out << text;
    out.flush();
    if (!out) return make_error("write failed for '{}'", tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return make_error("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
  return {};
}

}  // namespace grainlab
