#pragma once
// Helpers for the meshing tests: a scratch folder per test, and a check that an input
// error names exactly the file and line it should.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <system_error>

#include <unistd.h>

#include "rad/meshing/input_error.h"

namespace rad::meshing::test {

namespace fs = std::filesystem;

inline fs::path data_dir() { return fs::path(RAD_TEST_DATA) / "meshing"; }

/// A fresh folder under the system temp dir, removed (with its contents) at destruction.
class ScratchDir {
 public:
  ScratchDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "rad_meshing_";
    if (info != nullptr) name += std::string(info->test_suite_name()) + "_" + info->name() + "_";
    name += std::to_string(::getpid()) + "_" + std::to_string(counter++);
    path_ = fs::temp_directory_path() / name;
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const fs::path& path() const { return path_; }

  /// Writes `text` to `name` inside the folder and returns the full path.
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream out(p, std::ios::binary);
    out << text;
    return p;
  }

 private:
  fs::path path_;
};

/// Runs `fn` and checks it throws InputError for `file`:`line` whose message contains
/// `message_part`. Returns the full what() text for further checks.
inline std::string expect_input_error(const std::function<void()>& fn, const fs::path& file,
                                      int line, const std::string& message_part) {
  try {
    fn();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), line) << e.what();
    const std::string prefix =
        line > 0 ? file.string() + ":" + std::to_string(line) + ": " : file.string() + ": ";
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
    EXPECT_NE(what.find(message_part), std::string::npos)
        << "message: " << what << "\nexpected to contain: " << message_part;
    return what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected InputError (" << message_part << "), nothing was thrown";
  return {};
}

}  // namespace rad::meshing::test
