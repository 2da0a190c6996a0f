#include "loader_common.h"

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "rad/meshing/input_error.h"

namespace rad::meshing::detail {

std::string read_text_file(const std::filesystem::path& path, const std::string& reported_file,
                           int reported_line, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(reported_file, reported_line,
                     "cannot open " + what + " '" + path.string() + "': it is a folder");
  }
  // A device or FIFO (an mtllib naming /dev/zero, a uri naming a pipe) would block or
  // read forever: only regular files (or links to them) are read.
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    throw InputError(reported_file, reported_line,
                     "cannot open " + what + " '" + path.string() + "': not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(reported_file, reported_line,
                     "cannot open " + what + " '" + path.string() + "'");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw InputError(reported_file, reported_line,
                     "cannot read " + what + " '" + path.string() + "'");
  }
  return std::move(text).str();
}

namespace {
bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
}  // namespace

std::vector<std::string_view> split_blanks(std::string_view s) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_blank(s[i])) ++i;
    const size_t start = i;
    while (i < s.size() && !is_blank(s[i])) ++i;
    if (i > start) tokens.push_back(s.substr(start, i - start));
  }
  return tokens;
}

std::string_view trim_blanks(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::optional<double> parse_double(std::string_view token) {
  std::string_view t = token;
  if (t.size() > 1 && t[0] == '+' && t[1] != '-' && t[1] != '+') t.remove_prefix(1);
  if (t.empty()) return std::nullopt;
  double value = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (end != t.data() + t.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves `value` untouched here; strtod tells overflow (HUGE_VAL) from
    // underflow (a value that rounds to zero or a subnormal).
    const std::string copy(t);
    return std::strtod(copy.c_str(), nullptr);
  }
  if (ec != std::errc()) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer(std::string_view token) {
  std::string_view t = token;
  if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);
  if (t.empty()) return std::nullopt;
  long long value = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (end != t.data() + t.size()) return std::nullopt;
  // Too many digits is still an integer: saturate so the caller says "out of range".
  if (ec == std::errc::result_out_of_range)
    return t[0] == '-' ? std::numeric_limits<long long>::min()
                       : std::numeric_limits<long long>::max();
  if (ec != std::errc()) return std::nullopt;
  return value;
}

std::string format_number(double v) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(v);
}

}  // namespace rad::meshing::detail
