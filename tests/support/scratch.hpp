#pragma once
// A scratch folder per test process, shared by the test programs: <tmp>/grainlab-<program>-<pid>,
// created empty on first use and removed when the process ends. ctest runs every test case in
// its own process (gtest_discover_tests), possibly two at a time and beside another checkout's
// tests, so a fixed path in /tmp would be written by two of them at once; the pid keeps them apart.
#include <filesystem>
#include <string>

#include <unistd.h>

namespace grainlab::test {

namespace detail {
struct ScratchRoot {
  std::filesystem::path path;
  explicit ScratchRoot(const std::string& program)
      : path(std::filesystem::temp_directory_path() / ("grainlab-" + program + "-" + std::to_string(::getpid()))) {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
    std::filesystem::create_directories(path);
  }
  // The root and its removal live in one static object, so the folder goes when it does (a
  // copy of the path in a second static could outlive or predecease it).
  ~ScratchRoot() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};
}  // namespace detail

/// The process's scratch folder for `program` (one name per test program), or its subfolder
/// `sub`, created if missing. Removed, with everything in it, at exit.
inline std::filesystem::path scratch_dir(const std::string& program, const std::string& sub = {}) {
  static detail::ScratchRoot root(program);
  if (sub.empty()) return root.path;
  const auto d = root.path / sub;
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace grainlab::test
