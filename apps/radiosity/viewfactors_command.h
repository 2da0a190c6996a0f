#pragma once
// `radiosity viewfactors`: the surface-to-surface view-factor matrix of a scene as CSV
// (what thermal engineers use View3D for), with areas, row sums and reciprocity.
namespace CLI {
class App;
}

namespace rad::app {

/// Adds the subcommand to `app`; run() when it was chosen returns the exit code (it
/// throws meshing::InputError / CLI::Error for bad input).
struct ViewFactorsCommand {
  CLI::App* command = nullptr;
  int run() const;
};
ViewFactorsCommand add_viewfactors_command(CLI::App& app);

}  // namespace rad::app
