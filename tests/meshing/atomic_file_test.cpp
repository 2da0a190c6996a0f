// core::write_atomically against what sits at the output path (issue 16, defects 1 and 6):
// a symbolic link is followed (its target replaced, the link kept), a FIFO, a folder or a
// link to a device is refused and left as it is, and a failed rename says why.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "rad/core/atomic_file.h"

namespace fs = std::filesystem;

namespace {

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rad_atomic_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static void put(const fs::path& p, const std::string& text) {
    rad::core::write_atomically(p, [&](const fs::path& tmp) { std::ofstream(tmp) << text; });
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // The error write_atomically throws for `p` (empty: none).
  static std::string error_of(const fs::path& p) {
    try {
      put(p, "new");
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(AtomicFile, ASymlinkIsFollowedAndKept) {
  fs::create_directories(dir_ / "real");
  put(dir_ / "real" / "out.csv", "old");
  fs::create_symlink("real/out.csv", dir_ / "link.csv");  // relative to the link's folder
  put(dir_ / "link.csv", "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link.csv")));
  EXPECT_EQ(slurp(dir_ / "real" / "out.csv"), "new");
  // A chain of links, and a dangling one (its target is created).
  fs::create_symlink(dir_ / "link.csv", dir_ / "link2.csv");
  put(dir_ / "link2.csv", "newer");
  EXPECT_EQ(slurp(dir_ / "real" / "out.csv"), "newer");
  fs::create_symlink("missing.csv", dir_ / "dangling.csv");
  put(dir_ / "dangling.csv", "made");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "dangling.csv")));
  EXPECT_EQ(slurp(dir_ / "missing.csv"), "made");
  EXPECT_EQ(rad::core::atomic_target(dir_ / "link2.csv"), dir_ / "real/out.csv");
}

TEST_F(AtomicFile, FifoFolderAndDeviceAreRefusedAndLeftAlone) {
  const fs::path fifo = dir_ / "pipe.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of(fifo).find("it is a FIFO, not a regular file"), std::string::npos) << error_of(fifo);
  EXPECT_TRUE(fs::is_fifo(fifo));
  fs::create_directories(dir_ / "folder.vtp");
  EXPECT_NE(error_of(dir_ / "folder.vtp").find("it is a folder"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir_ / "folder.vtp"));
  // A link to a device (never the device itself: run as root, a broken writer would replace
  // it): refused, and the link is still a link.
  fs::create_symlink("/dev/null", dir_ / "null.vtp");
  EXPECT_NE(error_of(dir_ / "null.vtp").find("a character device ('/dev/null')"), std::string::npos)
      << error_of(dir_ / "null.vtp");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "null.vtp")));
  // A loop of links.
  fs::create_symlink("b.csv", dir_ / "a.csv");
  fs::create_symlink("a.csv", dir_ / "b.csv");
  EXPECT_NE(error_of(dir_ / "a.csv").find("too many levels of symbolic links"), std::string::npos);
  // Nothing left behind.
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(AtomicFile, AFailedRenameSaysWhy) {
  // The writer makes no file, so the rename fails: the message is the system's reason,
  // not "Success" (the clean-up used to overwrite the error code).
  try {
    rad::core::write_atomically(dir_ / "x.csv", [](const fs::path&) {});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("Success"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

}  // namespace
