// `radiosity export`: a baked solution as a mesh for other tools (io/export.h).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "commands.h"
#include "rad/io/baked_solution.h"
#include "rad/io/export.h"

namespace fs = std::filesystem;

namespace rad::app {
namespace {

struct ExportArgs {
  std::string solution;
  std::string output;
  double exposure = 0;
  bool quiet = false;
  bool json = false;
};

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

int run_export(const ExportArgs& a) {
  if (lower(fs::path(a.output).extension().string()) != ".ply")
    throw CLI::ValidationError("-o", "'" + a.output + "': export writes .ply");
  const io::BakedSolution s = io::read_solution(a.solution);
  fs::path out(a.output);
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  io::export_ply(s, out, a.exposure);
  if (a.json) {
    std::cout << nlohmann::json({{"command", "export"}, {"solution", a.solution}, {"output", a.output},
                                 {"cells", s.cells.size()}, {"points", s.points.size()}, {"exit_code", kExitOk}})
                     .dump(2)
              << "\n";
  } else if (!a.quiet) {
    std::cout << "exported " << s.cells.size() << " elements, " << s.points.size() << " vertices to " << a.output
              << "\n";
  }
  return kExitOk;
}

}  // namespace

Command add_export_command(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* c = app.add_subcommand("export", "Export a baked solution as a vertex-coloured mesh");
  c->add_option("solution", a->solution, "Solution file (.vtp)")->required();
  c->add_option("-o,--output", a->output, "Mesh to write (.ply)")->required();
  c->add_option("--exposure", a->exposure, "Exposure of the 8-bit colours, EV stops")->capture_default_str();
  c->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
  c->add_flag("--json", a->json, "Print a JSON summary on stdout");
  return {c, [a] { return run_export(*a); }};
}

}  // namespace rad::app
