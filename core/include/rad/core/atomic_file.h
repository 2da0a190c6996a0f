#pragma once
#include <filesystem>
#include <functional>

namespace rad::core {

/// Writes a file so that `path` is either left untouched or replaced by a complete file:
/// `write` is called with a temporary path in the same folder, which is then renamed
/// over `path`. If `write` throws, the temporary file is removed and the exception
/// propagates. The folder must exist (a clear std::runtime_error otherwise). A `path` that
/// is a symbolic link is followed: its target is replaced and the link kept. A `path`
/// (or link target) that exists but is not a regular file -- a device such as /dev/full, a
/// FIFO, a folder -- is refused (std::runtime_error naming it), never replaced. A failed
/// rename reports the system's reason ("No space left on device", ...).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// The file write_atomically(path) replaces: `path` with its symbolic links followed.
/// Throws std::runtime_error for a path that exists and is not a regular file (after the
/// links), or a link loop. For checking an output path before the work that fills it.
std::filesystem::path atomic_target(const std::filesystem::path& path);

}  // namespace rad::core
