#pragma once
// Result folders: created on demand, never overwritten. Every command that writes files goes
// through here, so "a run never overwrites or truncates earlier results" holds in one place.
#include <filesystem>
#include <string>
#include <vector>

#include "core/expected.hpp"

namespace grainlab {

/// Creates `dir` (and parents) if needed. Fails, naming the file, if any of `files` (names
/// relative to `dir`) already exists there: the caller must choose another -o DIR.
Expected<std::filesystem::path> prepare_output_dir(const std::filesystem::path& dir,
                                                   const std::vector<std::string>& files);

/// A folder name that does not exist yet: `base` itself, else base-2, base-3, ...
std::filesystem::path unused_path(const std::filesystem::path& base);

/// Writes `text` to `path` through a temporary file and a rename, so a reader never sees a
/// half-written file and an interrupted write leaves no truncated result.
Expected<void> write_text_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace grainlab
