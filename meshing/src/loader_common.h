#pragma once
// Helpers shared by the OBJ, MTL and TOML readers (private to meshing).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rad/meshing/scene.h"

namespace rad::meshing::detail {

/// Whole file as text; throws InputError(file, line, "cannot open file ...") naming
/// `reported_file`/`reported_line`, which may be the file that referenced it.
std::string read_text_file(const std::filesystem::path& path, const std::string& reported_file,
                           int reported_line, const std::string& what = "file");

/// Splits on blanks (space, tab, CR, FF, VT).
std::vector<std::string_view> split_blanks(std::string_view s);
std::string_view trim_blanks(std::string_view s);

/// Parses a whole token as a double (a leading '+' is allowed, as strtod allows it).
/// Returns nullopt when the token is not a number or has trailing characters. A value
/// too large for a double comes back as +-infinity and one too small as (near) zero,
/// so that callers give one "not finite" message for both inf and 1e999.
std::optional<double> parse_double(std::string_view token);
/// A whole token as an integer; one with too many digits saturates to the long long range.
std::optional<long long> parse_integer(std::string_view token);

/// Shortest text that reads back as the same double ("1.2", not "1.200000").
std::string format_number(double v);

/// Scene::load_scene for ".toml" files.
Scene load_toml_scene(const std::filesystem::path& path);

}  // namespace rad::meshing::detail
