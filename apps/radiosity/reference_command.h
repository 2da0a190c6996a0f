#pragma once
// `radiosity reference`: the independent path-traced reference of a scene (per-surface
// means, values at points, an EXR image), each with its standard error.
namespace CLI {
class App;
}

namespace rad::app {

/// Adds the subcommand to `app`; returns a function to call when it was chosen, which
/// returns the exit code (it throws meshing::InputError / CLI::Error for bad input).
struct ReferenceCommand {
  CLI::App* command = nullptr;
  int run() const;
};
ReferenceCommand add_reference_command(CLI::App& app);

}  // namespace rad::app
