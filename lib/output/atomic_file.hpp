#pragma once
// Atomic file output: content goes to a temporary file in the same directory, is flushed, and
// is renamed over the target only when complete, so an interrupted or failed run never leaves
// a half-written file. Result sets of several files are written as one folder
// (result_folder.hpp).
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace trajopt::output {

// Writes `content` to `path` atomically, creating parent directories. Throws
// std::runtime_error naming the path on failure (the temporary file is removed).
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// Writes `content` to a new file `path`, flushed and fsync'ed. Throws std::runtime_error
// "cannot write <shown>: <reason>" (shown: the name to report, default `path`).
void write_synced_file(const std::filesystem::path& path, std::string_view content, const std::string& shown = {});

// A set of named files (name → content) written into one folder.
using FileSet = std::vector<std::pair<std::string, std::string>>;

// Writes each file of `files` into `dir` atomically, one by one (for folders that are not result
// sets, e.g. a sweep's own files; a result set is write_result_folder's).
void write_files_atomically(const std::filesystem::path& dir, const FileSet& files);

}  // namespace trajopt::output
