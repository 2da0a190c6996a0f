#pragma once
#include <filesystem>
#include <functional>

namespace rad::core {

/// Writes a file so that `path` is either left untouched or replaced by a complete file:
/// `write` is called with a temporary path in the same folder, which is then renamed
/// over `path`. If `write` throws, the temporary file is removed and the exception
/// propagates. The folder must exist (a clear std::runtime_error otherwise).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

}  // namespace rad::core
