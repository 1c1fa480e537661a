#pragma once
// Atomic file output: content goes to a temporary file in the same directory, is flushed, and
// is renamed over the target only when complete, so an interrupted or failed run never leaves
// a half-written CSV.
#include <filesystem>
#include <string_view>

namespace trajopt::output {

// Writes `content` to `path` atomically, creating parent directories. Throws
// std::runtime_error naming the path on failure (the temporary file is removed).
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace trajopt::output

#include <string>
#include <utility>
#include <vector>

namespace trajopt::output {

// A set of named files (name → content) written into one directory, each atomically.
using FileSet = std::vector<std::pair<std::string, std::string>>;
void write_files_atomically(const std::filesystem::path& dir, const FileSet& files);

// Why files could not be written into `dir` (which need not exist yet): it is not a directory,
// or its nearest existing ancestor is not a writable directory. Empty when it looks usable —
// checked before long work so that a bad --out fails at once, with nothing written.
std::string unusable_output_directory(const std::filesystem::path& dir);

}  // namespace trajopt::output
