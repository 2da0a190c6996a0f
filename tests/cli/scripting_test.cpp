// The CLI for scripts (issue 14): documented exit codes, --json summaries, no display
// needed but for `view`, unknown subcommands named, extensions in any case.
#include <csignal>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "rad/io/baked_solution.h"

namespace {

using rad::test::CliResult;
using rad::test::slurp;
namespace fs = std::filesystem;

const std::string kCornell = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";

class Scripting : public rad::test::TempDirTest {
 protected:
  // A coarse Cornell box bake (about a second), shared by the tests that need a solution.
  fs::path baked() {
    const fs::path vtp = dir_ / "cb.vtp";
    if (!fs::exists(vtp)) {
      const CliResult r = run("bake '" + kCornell + "' -o '" + vtp.string() +
                              "' -q --patch-size 160 --element-size 40 --tolerance 1e-2");
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    return vtp;
  }
  // Runs with an empty environment: no DISPLAY, no PATH (so no xvfb-run either).
  CliResult run_bare(const std::string& args) { return run_shell(dir_, "env -i " + args); }
  // A shell command line (not only radiosity's arguments), its output captured in `dir`.
  static CliResult run_shell(const fs::path& dir, const std::string& args) {
    const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
    const std::string cmd = args + " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
};

TEST_F(Scripting, UnknownSubcommandIsNamedAndBadInput) {
  const CliResult r = run("bakee x.toml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown subcommand 'bakee'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bake"), std::string::npos) << r.err;
}

TEST_F(Scripting, MalformedFlagValueAndUnknownCameraAreBadInput) {
  EXPECT_EQ(run("bake '" + kCornell + "' -o x.vtp --tolerance abc").exit_code, 2);
  const CliResult r = run("render '" + baked().string() + "' -o '" + (dir_ / "x.png").string() + "' --camera nope");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no camera named 'nope'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'front'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

TEST_F(Scripting, BakeJsonSummaryOnStdout) {
  const fs::path vtp = dir_ / "j.vtp";
  const CliResult r =
      run("bake '" + kCornell + "' -o '" + vtp.string() + "' -q --json --patch-size 160 --element-size 40 --tolerance 1e-2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // stdout is the JSON document alone
  EXPECT_EQ(j.at("command"), "bake");
  EXPECT_EQ(j.at("exit_code"), 0);
  EXPECT_TRUE(j.at("converged").get<bool>());
  EXPECT_EQ(j.at("solver"), "hierarchical");
  EXPECT_EQ(j.at("surfaces").size(), 20u);
  // The same numbers as the solution file's report.
  const auto meta = rad::io::read_solution(vtp).metadata;
  EXPECT_EQ(std::to_string(j.at("elements").get<long long>()), meta.at("report.elements"));
  EXPECT_NEAR(j.at("residual").get<double>(), std::stod(meta.at("report.residual")), 1e-15);
  double area = 0;
  for (const auto& s : j.at("surfaces")) area += s.at("area_m2").get<double>();
  EXPECT_NEAR(area, 1.916, 0.01);  // the Cornell box's surface area, m^2 (walls, blocks, light)
}

TEST_F(Scripting, StoppedEarlyExitsOneInterruptedExits130) {
  const fs::path vtp = dir_ / "cap.vtp";
  CliResult r = run("bake '" + kCornell + "' -o '" + vtp.string() + "' -q --solver gauss-seidel --max-iterations 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(fs::exists(vtp));
  // Ctrl-C during a long solve (the Cornell box, progressive with exact visibility to 1e-12:
  // over 10 s; interrupted once its first shot is reported):
  // the solution is still written, marked as stopped, and the exit code is 130.
  const fs::path office = dir_ / "long.vtp", progress = dir_ / "progress.txt", script = dir_ / "ctrl_c.sh";
  {
    std::ofstream sh(script);
    sh << "'" << RAD_BINARY << "' bake '" << kCornell << "' -o '" << office.string()
       << "' --solver progressive --visibility exact --tolerance 1e-12 2>'" << progress.string() << "' >/dev/null &\n"
       << "pid=$!\n"
       << "for i in $(seq 300); do sleep 0.2; grep -q 'shot ' '" << progress.string() << "' && break; done\n"
       << "kill -INT $pid\nwait $pid\n";
  }
  r = run_shell(dir_, "bash '" + script.string() + "'");
  EXPECT_EQ(r.exit_code, 130) << slurp(progress) << r.err;
  ASSERT_TRUE(fs::exists(office)) << slurp(progress);
  const auto meta = rad::io::read_solution(office).metadata;
  EXPECT_EQ(meta.at("report.stop_reason"), "cancelled");
  EXPECT_EQ(meta.at("report.converged"), "false");
  EXPECT_EQ(meta.at("report.residual"), "nan");  // Ctrl-C stops at once: no residual pass
}

TEST_F(Scripting, RenderNeedsNoDisplayNorXvfb) {
  const fs::path vtp = baked();
  const CliResult r = run_bare(std::string("'") + RAD_BINARY + "' render '" + vtp.string() + "' -o '" +
                               (dir_ / "CB.PNG").string() + "' --width 64 --height 48 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "CB.PNG"));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("camera"), "front");
  EXPECT_GT(j.at("exposure_scale").get<double>(), 0);
}

TEST_F(Scripting, ViewWithoutADisplayFailsAtOnce) {
  const CliResult r = run_bare(std::string("'") + RAD_BINARY + "' view '" + baked().string() + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("needs a display"), std::string::npos) << r.err;
}

TEST_F(Scripting, ExportJsonAndExtensionsInAnyCase) {
  const fs::path vtp = baked();
  const CliResult r = run("export '" + vtp.string() + "' -o '" + (dir_ / "CB.GLB").string() + "' --ev 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("exposure_mode"), "ev");
  EXPECT_DOUBLE_EQ(j.at("exposure_scale").get<double>(), 2.0);
  const std::string glb = slurp(dir_ / "CB.GLB");
  ASSERT_GT(glb.size(), 20u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_EQ(run("export '" + vtp.string() + "' -o '" + (dir_ / "x.stl").string() + "'").exit_code, 2);
  EXPECT_EQ(run("export '" + vtp.string() + "' -o x.glb --ev 1 --white 3").exit_code, 2);  // one exposure only
}

}  // namespace
