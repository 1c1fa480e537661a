#pragma once
// A result set is one folder, replaced as a whole: its files are written into a fresh sibling
// folder `.<name>.tmp-<pid>-<n>`, synced, and swapped in with one rename (Linux
// RENAME_EXCHANGE), then the previous set is deleted. A reader, a crash (even SIGKILL) or a
// second run writing into the same folder at the same time therefore never leaves a folder that
// mixes two sets: it holds the previous set or a new one, complete. Temporaries left by a killed
// process are removed by the next write beside them.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "output/atomic_file.hpp"

namespace trajopt::output {

// The names of every file trajopt writes into a result folder. A folder that holds only these
// (and temporaries of them) may be replaced; any other entry is the user's, and such a folder
// is never replaced.
const std::vector<std::string>& result_file_names();

// Why a result set cannot be written to `dir` (empty when it can): it is not a directory, it
// holds something that is not a trajopt result file, it is (or contains) the current folder,
// or no folder can be created where it would go (probed by creating and removing one). Checked
// before long work, so that a bad --out is invalid input with nothing written.
std::string unusable_result_folder(const std::filesystem::path& dir);

// Why `dir` cannot take files written one by one (a folder that is not a result set, e.g. a
// sweep's): it is not a directory, or no folder can be created in it or where it would go.
std::string unusable_output_folder(const std::filesystem::path& dir);

// Writes `files` as the new content of `dir` (created with its parents if needed), replacing an
// earlier result set as a whole. Throws std::runtime_error naming the file on any failure
// (disk full, I/O error, a folder that became unusable); `dir` is then left as it was and the
// staging folder is removed. after_file (tests) is called after each complete file.
void write_result_folder(const std::filesystem::path& dir, const FileSet& files,
                         const std::function<void(std::size_t files_done)>& after_file = {});

// Removes the staging folders of `dir` (`.<name>.tmp-<pid>-<n>`, `.<name>.old-<pid>-<n>`) whose
// process no longer runs; returns how many.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace trajopt::output
