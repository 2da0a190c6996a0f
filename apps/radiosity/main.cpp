// radiosity: the command-line front end. Thin on purpose: each subcommand lives in its own
// file (commands.h) and calls the libraries; this file parses, dispatches, and turns
// errors into messages and the documented exit codes (commands.h, README "Exit codes").
#include <cctype>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench_command.h"
#include "commands.h"
#include "rad/core/input_error.h"
#include "reference_command.h"
#include "viewfactors_command.h"

namespace {

const char* kSubcommands[] = {"bake", "render", "export", "view", "viewfactors", "bench", "reference"};

// "radiosity bakee x": CLI11 would say "The following argument was not expected: bakee";
// name it as an unknown subcommand, with the ones there are.
bool unknown_subcommand(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string first = argv[1];
  for (const char* s : kSubcommands)
    if (first == s) return false;
  std::cerr << "error: unknown subcommand '" << first << "' (subcommands:";
  for (const char* s : kSubcommands) std::cerr << " " << s;
  std::cerr << "; radiosity --help lists them)\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rad::app;
  CLI::App app{
      "radiosity: view-independent diffuse global illumination.\n"
      "Bake a scene once, then render, export or walk through the solution.\n"
      "Exit codes: 0 done (converged), 1 stopped early or not converged, 2 bad input,\n"
      "3 failed while working, 130 interrupted (Ctrl-C)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "radiosity 0.1.0");

  std::vector<Command> commands = {add_bake_command(app), add_render_command(app), add_export_command(app),
                                   add_bench_command(app), add_view_command(app, argc, argv)};
  const ViewFactorsCommand viewfactors = add_viewfactors_command(app);
  const ReferenceCommand reference = add_reference_command(app);
  commands.push_back({viewfactors.command, [&viewfactors] { return viewfactors.run(); }});
  commands.push_back({reference.command, [&reference] { return reference.run(); }});

  if (unknown_subcommand(argc, argv)) return kExitInput;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A malformed or missing flag is bad input like any other: exit 2 (not CLI11's own
    // codes), with CLI11's message naming the flag.
    app.exit(e);
    return kExitInput;
  }

  try {
    for (const Command& c : commands)
      if (*c.command) return c.run();
  } catch (const rad::core::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  } catch (const CLI::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}
