#pragma once
// File names: one rule for every reader and writer.
#include <cctype>
#include <filesystem>
#include <string>

namespace rad::core {

/// The extension of `path` in lower case (".glb" for "BOX.GLB", "" for none): every
/// format is picked by its extension in any case.
inline std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

}  // namespace rad::core
