#pragma once
// Reading an input file whole, bounded: only regular files (a FIFO would block, /dev/zero never
// ends), at most limits::max_file_bytes. "-" is standard input (same bound).
#include <stdexcept>
#include <string>

namespace trajopt::scenario {

// Why a file could not be read, as a predicate of the file ("is a directory", "is not a regular
// file (a FIFO)", "is larger than 16 MiB"); unopenable(): it does not exist or cannot be opened.
// Callers add the file and the place that names it.
class FileReadError : public std::runtime_error {
 public:
  explicit FileReadError(const std::string& why, bool unopenable = false)
      : std::runtime_error(why), unopenable_(unopenable) {}
  bool unopenable() const { return unopenable_; }

 private:
  bool unopenable_;
};

// The whole content of `path` ("-": standard input). Throws FileReadError.
std::string read_text_file(const std::string& path);

// How standard input is named in messages.
inline constexpr const char* stdin_name = "<stdin>";

}  // namespace trajopt::scenario
