// Issue 16's defects at the CLI, each as it was reported: NaN and out-of-range values that
// fell back to defaults or were accepted, a --unit ignored beside a .toml, overflowing
// emission reported as converged, and outputs that replaced what sat at their path.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_support.h"

namespace fs = std::filesystem;

namespace {

class Robust : public rad::test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    std::ofstream(dir_ / "s.mtl") << "newmtl white\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\n";
    std::ofstream(dir_ / "s.obj") << "mtllib s.mtl\no floor\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n"
                                     "f 1 4 3 2\no lamp\nusemtl lamp\nv 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\nf 5 6 7 8\n";
  }
  std::string scene() const { return "'" + (dir_ / "s.obj").string() + "'"; }
  std::string out() const { return "'" + (dir_ / "out.vtp").string() + "'"; }
  fs::path toml(const std::string& extra) {
    const fs::path p = dir_ / "s.toml";
    std::ofstream(p) << "unit = \"m\"\n[[mesh]]\nfile = \"s.obj\"\n" << extra;
    return p;
  }
};

TEST_F(Robust, NanAndInfinityOnTheCommandLineAreRefusedNamingTheFlag) {
  for (const std::string flag : {"--tolerance", "--element-size", "--patch-size", "--max-seconds", "--max-matrix-MiB",
                                 "--ff-tolerance"}) {
    for (const std::string value : {"nan", "inf", "-inf"}) {
      const auto r = run("bake " + scene() + " -o " + out() + " -q " + flag + " " + value);
      EXPECT_EQ(r.exit_code, 2) << flag << " " << value << ": " << r.err;
      EXPECT_NE(r.err.find(flag), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find("17976931348623157"), std::string::npos) << "DBL_MAX in digits: " << r.err;
      EXPECT_FALSE(fs::exists(dir_ / "out.vtp"));
    }
  }
  const auto huge = run("bake " + scene() + " -o " + out() + " --max-seconds 1e999");
  EXPECT_EQ(huge.exit_code, 2);
  EXPECT_NE(huge.err.find("out of range"), std::string::npos) << huge.err;
}

TEST_F(Robust, NegativeSeedAndUnitBesideATomlAreRefused) {
  const auto seed = run("bake " + scene() + " -o " + out() + " --seed -1");
  EXPECT_EQ(seed.exit_code, 2) << seed.err;
  EXPECT_NE(seed.err.find("--seed"), std::string::npos);
  const fs::path t = toml("");
  const auto unit = run("bake '" + t.string() + "' -o " + out() + " --unit mm");
  EXPECT_EQ(unit.exit_code, 2) << unit.err;
  EXPECT_NE(unit.err.find("--unit: applies to a bare"), std::string::npos) << unit.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.vtp"));
  EXPECT_EQ(run("bake " + scene() + " -o " + out() + " -q --unit mm").exit_code, 0);  // a bare OBJ takes it
}

TEST_F(Robust, ScenesSolverValuesAreBoundedAsTheFlagsAre) {
  // tolerance = 10 (the CLI allows [1e-12, 1]) and visibility_rays = 1e9 (grew to 24 GB).
  const fs::path t1 = toml("[solver]\ntolerance = 10\n");
  const auto r1 = run("bake '" + t1.string() + "' -o " + out());
  EXPECT_EQ(r1.exit_code, 2);
  EXPECT_NE(r1.err.find("s.toml:5: 'tolerance' must be between 1e-12 and 1, got 10"), std::string::npos) << r1.err;
  const fs::path t2 = toml("[solver]\nvisibility_rays = 1000000000\n");
  const auto start = std::chrono::steady_clock::now();
  const auto r2 = run("bake '" + t2.string() + "' -o " + out());
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.err.find("s.toml:5: 'visibility_rays' must be between 1 and 4096"), std::string::npos) << r2.err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30);
  EXPECT_FALSE(fs::exists(dir_ / "out.vtp"));
}

TEST_F(Robust, OverflowingEmissionOrPowerIsRefusedNotConverged) {
  std::ofstream(dir_ / "s.mtl") << "newmtl white\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0.5 0.5 0.5\nKe 1e300 1 1\n";
  const auto ke = run("bake " + scene() + " -o " + out());
  EXPECT_EQ(ke.exit_code, 2) << ke.out << ke.err;
  EXPECT_NE(ke.err.find("too large"), std::string::npos) << ke.err;
  EXPECT_EQ(ke.out.find("nan"), std::string::npos);
  std::ofstream(dir_ / "s.mtl") << "newmtl white\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0.5 0.5 0.5\n";
  const fs::path t = toml("[[light]]\nposition = [0.5, 0.5, 0.5]\npower_W = 1e308\n");
  const auto power = run("bake '" + t.string() + "' -o " + out());
  EXPECT_EQ(power.exit_code, 2) << power.out << power.err;
  EXPECT_NE(power.err.find("too large"), std::string::npos) << power.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.vtp"));
}

TEST_F(Robust, OutputThroughASymlinkUpdatesItsTargetAndAFifoIsRefused) {
  fs::create_directories(dir_ / "real");
  std::ofstream(dir_ / "real" / "sol.vtp") << "old";
  fs::create_symlink("real/sol.vtp", dir_ / "link.vtp");
  const auto r = run("bake " + scene() + " -q -o '" + (dir_ / "link.vtp").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link.vtp")));
  EXPECT_GT(fs::file_size(dir_ / "real" / "sol.vtp"), 1000u);  // the solution, not "old"
  const fs::path fifo = dir_ / "pipe.vtp";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto f = run("bake " + scene() + " -q -o '" + fifo.string() + "'");
  EXPECT_EQ(f.exit_code, 3) << f.err;
  EXPECT_NE(f.err.find("it is a FIFO, not a regular file"), std::string::npos) << f.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
}

}  // namespace
