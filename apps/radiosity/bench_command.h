#pragma once
// `radiosity bench`: bakes a scene over a sweep of settings and reports each run's speed
// against its error to a cached, much finer reference bake (docs/performance.md,
// "Speed against error").
#include <cstdint>
#include <string>

namespace rad::app {

struct BenchArgs {
  std::string scene;
  std::string out = "bench";
  bool quick = false;     ///< a tiny sweep for CI smoke tests
  int repeats = 0;        ///< timed repeats per configuration (median); 0: 3, or 1 with quick
  int threads = 0;        ///< solver threads, 0: all cores
  std::uint64_t seed = 1; ///< the bakes' sample patterns (bake --seed): their spread over seeds is the rays' noise
  std::string unit = "m"; ///< unit of a bare .obj
  /// Comma-separated lists overriding the sweep (empty: the defaults, see bench_command.cpp).
  double patch_size = 0;      ///< scene units; 0: the scene's (four times it with quick)
  std::string element_sizes;  ///< scene units, e.g. "80,40,20"
  std::string methods;        ///< method:rays-or-resolution, e.g. "raycast:16,hemicube:256"
  std::string solvers;        ///< solver:tolerance, e.g. "gauss-seidel:1e-3,direct"
  std::string patch_sizes;    ///< scene units, e.g. "160,80,40": a second sweep, at the scene's element size
  /// "path": the path-traced reference (`radiosity reference`, the default); "self": a
  /// fine bake of the same method (element size = finest swept / reference_factor).
  std::string reference = "path";
  double reference_rel_error = 0;          ///< path: per-surface target (0: 0.002, --quick 0.01)
  std::uint64_t reference_point_samples = 0;  ///< path: paths per fixed point (0: 1024, --quick 64)
  std::uint64_t reference_image_samples = 0;  ///< path: paths per pixel (0: 1024, --quick 16)
  double reference_factor = 4;  ///< self: reference element size = finest swept / this
  int render_size = 256;        ///< side of the renders compared by the image metric
  bool render = true;           ///< false: skip the render metric and the plot
};

/// Runs the sweep and writes DIR/results.csv, DIR/results.md, DIR/speed_vs_error.png and
/// the reference cache DIR/reference/. Each configuration runs in a forked child process,
/// so its peak memory is its own. Returns the process exit code; throws
/// meshing::InputError for a bad scene or flag and std::runtime_error for I/O failures.
int run_bench(const BenchArgs& args);

}  // namespace rad::app
