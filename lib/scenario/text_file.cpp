#include "scenario/text_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "scenario/limits.hpp"

namespace trajopt::scenario {

namespace {

std::string mib(std::size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

// Reads at most max_file_bytes + 1 bytes: one more than allowed proves the input too large
// without reading all of it.
std::string read_bounded(std::istream& in, const std::string& what) {
  std::string out;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    out.append(buf, static_cast<std::size_t>(in.gcount()));
    if (out.size() > limits::max_file_bytes)
      throw FileReadError(what + " is larger than " + mib(limits::max_file_bytes));
  }
  if (in.bad()) throw FileReadError("cannot be read", true);
  return out;
}

}  // namespace

std::string read_text_file(const std::string& path) {
  if (path == "-") return read_bounded(std::cin, "standard input");
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw FileReadError("does not exist", true);
  if (fs::is_directory(st)) throw FileReadError("is a directory");
  // Checked before opening: opening a FIFO blocks until a writer appears.
  if (!fs::is_regular_file(st))
    throw FileReadError(std::string("is not a regular file (") +
                        (fs::is_fifo(st) ? "a FIFO" : fs::is_character_file(st) || fs::is_block_file(st) ? "a device" : "a special file") +
                        ")");
  const auto size = fs::file_size(path, ec);
  if (!ec && size > limits::max_file_bytes)
    throw FileReadError("is larger than " + mib(limits::max_file_bytes) + " (" + std::to_string(size) + " bytes)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileReadError("cannot be opened", true);
  return read_bounded(in, "the file");
}

}  // namespace trajopt::scenario
