#include "rad/core/atomic_file.h"

#include <atomic>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

namespace rad::core {

namespace {

namespace fs = std::filesystem;

// What kind of non-regular file `s` is, for the message.
std::string kind_of(const fs::file_status& s) {
  switch (s.type()) {
    case fs::file_type::directory: return "a folder";
    case fs::file_type::block: return "a block device";
    case fs::file_type::character: return "a character device";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

}  // namespace

std::filesystem::path atomic_target(const std::filesystem::path& path) {
  fs::path target = path;
  std::error_code ec;
  // Follow symbolic links (at most 40, as the kernel does) to the file they name.
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    if (hops == 40) throw std::runtime_error(path.string() + ": cannot write: too many levels of symbolic links");
    const fs::path next = fs::read_symlink(target, ec);
    if (ec) throw std::runtime_error(path.string() + ": cannot write: " + ec.message());
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    throw std::runtime_error(path.string() + ": cannot write: it is " + kind_of(st) +
                             (target == path ? std::string() : " ('" + target.string() + "')") +
                             ", not a regular file (an output is written to a temporary file and renamed "
                             "over its path)");
  }
  return target;
}

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write) {
  // A symbolic link keeps pointing where it did: its target is replaced, not the link.
  const fs::path target = atomic_target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::runtime_error(path.string() + ": cannot write: folder '" + dir.string() +
                             "' does not exist");
  }
  static std::atomic<unsigned> counter{0};
  // Keep the real extension last: writers (VTK, OpenImageIO) pick the format from it.
  const fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) +
                              "_" + std::to_string(counter++) + target.extension().string());
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    const std::string why = ec.message();  // before the clean-up overwrites the error code
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error(path.string() + ": cannot write: " + why);
  }
}

}  // namespace rad::core
