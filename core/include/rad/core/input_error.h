#pragma once
#include <stdexcept>
#include <string>

namespace rad::core {

/// Error about user input. `what()` reads "FILE:LINE: message" (or "FILE: message"
/// when no line applies) so the CLI can print it as is.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, const std::string& message)
      : std::runtime_error(format(file, line, message)), file_(std::move(file)), line_(line) {}

  const std::string& file() const { return file_; }
  /// 1-based line number, 0 when the error is about the whole file.
  int line() const { return line_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& message) {
    return line > 0 ? file + ":" + std::to_string(line) + ": " + message : file + ": " + message;
  }
  std::string file_;
  int line_;
};

}  // namespace rad::core
