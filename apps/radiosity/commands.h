#pragma once
// The subcommands, one file each (bake_command.cpp, render_command.cpp, ...). Each adds
// itself to the CLI11 app and returns a Command whose run() does the work once parsing has
// picked it. No algorithms here: the libraries do the work, the commands parse flags,
// call them, print, and return an exit code (exit_codes below).
#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace rad::app {

/// Exit codes, the same for every subcommand (README, "Exit codes").
constexpr int kExitOk = 0;            ///< done (a bake: converged)
constexpr int kExitNotConverged = 1;  ///< a bake stopped early (--max-seconds, --max-iterations) or not converged
constexpr int kExitInput = 2;         ///< bad input: a file, a flag, a flag's value
constexpr int kExitRuntime = 3;       ///< failed while working (I/O, out of memory, ...)
constexpr int kExitInterrupted = 130; ///< stopped by Ctrl-C (a bake still writes its solution)

struct Command {
  CLI::App* command = nullptr;
  std::function<int()> run;
};

Command add_bake_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_export_command(CLI::App& app);
Command add_view_command(CLI::App& app, int argc, char** argv);
Command add_bench_command(CLI::App& app);

}  // namespace rad::app
