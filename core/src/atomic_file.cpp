#include "rad/core/atomic_file.h"

#include <atomic>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

namespace rad::core {

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write) {
  namespace fs = std::filesystem;
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::runtime_error(path.string() + ": cannot write: folder '" + dir.string() +
                             "' does not exist");
  }
  static std::atomic<unsigned> counter{0};
  // Keep the real extension last: writers (VTK, OpenImageIO) pick the format from it.
  const fs::path tmp = dir / ("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) +
                              "_" + std::to_string(counter++) + path.extension().string());
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot write: " + ec.message());
  }
}

}  // namespace rad::core
