#pragma once
// The one exception type of the scenario layer. what() is "FILE:LINE: KEY: message"; the line
// is omitted where none exists (e.g. an override from --set, whose "file" reads
// "--set KEY=VALUE"), the key where the problem concerns a whole file (syntax error, empty file).
#include <stdexcept>
#include <string>

namespace trajopt::scenario {

class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, std::string key, std::string message)
      : std::runtime_error(format(file, line, key, message)),
        file_(std::move(file)), line_(line), key_(std::move(key)), message_(std::move(message)) {}

  const std::string& file() const { return file_; }   // source file, or "--set KEY=VALUE"
  int line() const { return line_; }                  // 1-based; 0 = no line
  const std::string& key() const { return key_; }     // dotted path, e.g. vehicle.stages.1.isp_s
  const std::string& message() const { return message_; }

  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& message) {
    std::string s;
    if (!file.empty()) {
      s += file;
      if (line > 0) s += ":" + std::to_string(line);
      s += ": ";
    }
    if (!key.empty()) s += key + ": ";
    s += message;
    return s;
  }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string message_;
};

}  // namespace trajopt::scenario
