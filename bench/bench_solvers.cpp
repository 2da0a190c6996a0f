// Time to accuracy of the four solvers on the bundled Cornell box: for each solver the
// wall time of the solve that reaches a relative error of 1e-2, 1e-3, 1e-4 against the
// direct solution of the same mesh. The form-factor rows are computed once, timed, and
// served to every run from a cache (they are the same work for every solver, and on a
// shared machine their seconds vary more than the solvers differ); the table gives the
// solve proper and the rows apart. Each solver runs at a ladder of tolerances; the time
// to an accuracy is that of the fastest run whose error is within it (normally the
// loosest tolerance that gets there), the best of `repeats` runs. Error: sum_j A_j sum_c |B_jc - B*_jc| / sum_j A_j sum_c B*_jc (the power norm
// of the stopping rule); the largest per-element error is printed too.
//
//   build/release/bench/bench_solvers [patch_size_mm=70] [repeats=1] [threads=0] [element_size_mm=patch]
//
// Prints a Markdown table (docs/performance.md, "Solvers: time to accuracy").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/solver/form_factors.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"

using namespace rad;

namespace {

struct Errors {
  double power = 0, max = 0;
};

Errors errors(const meshing::Hierarchy& h, const solver::Solution& s, const solver::Solution& ref) {
  Errors e;
  double num = 0, den = 0;
  for (size_t j = 0; j < h.elements.size(); ++j) {
    const double A = h.elements[j].area;
    for (int c = 0; c < 3; ++c) {
      const double d = std::abs(s.radiosity[j][c] - ref.radiosity[j][c]);
      num += A * d;
      den += A * ref.radiosity[j][c];
      // Per element, relative to the element's own B where it is not dark.
      if (ref.radiosity[j][c] > 1e-6 * ref.radiosity[j].max())
        e.max = std::max(e.max, d / ref.radiosity[j][c]);
    }
  }
  e.power = num / den;
  return e;
}

// Every row computed once up front; row() hands out copies (thread-safe: read only).
class PrecomputedEngine final : public solver::FormFactorEngine {
 public:
  PrecomputedEngine(const meshing::Hierarchy& h, const solver::FormFactorSettings& s)
      : inner_(solver::make_form_factor_engine(h, s)), rows_(h.patches.size()) {
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t p = 0; p < rows_.size(); ++p) rows_[p] = inner_->row(static_cast<int>(p));
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::vector<solver::FormFactorEntry> row(int patch) const override { return rows_[size_t(patch)]; }
  uint64_t rays_cast() const override { return inner_->rays_cast(); }
  const solver::Visibility& visibility() const override { return inner_->visibility(); }
  solver::FormFactorMethod method() const override { return inner_->method(); }
  double seconds = 0;

 private:
  std::unique_ptr<solver::FormFactorEngine> inner_;
  std::vector<std::vector<solver::FormFactorEntry>> rows_;
};

struct Run {
  double tolerance, seconds, ff_seconds, power_error, max_error;
  int iterations;
};

}  // namespace

int main(int argc, char** argv) {
  const double size = argc > 1 ? std::atof(argv[1]) : 70.0;
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 0;
  // A smaller element size gives the two-level system (patches shoot, elements receive).
  const double element_size = argc > 4 ? std::atof(argv[4]) : size;
  const meshing::Scene scene =
      meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
  meshing::MeshingOptions o;
  o.patch_size = size;
  o.element_size = element_size;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, o);
  std::printf("Cornell box, patch %g mm, element %g mm: %zu patches, %zu elements, %d threads\n", size,
              element_size, h.patches.size(), h.elements.size(), threads);

  const PrecomputedEngine engine(h, solver::SolverSettings{}.form_factors);
  std::printf("rows: %.3f s for all %zu patches (the same for every solver)\n", engine.seconds,
              h.patches.size());

  auto timed = [&](solver::SolverSettings s, double& seconds) {
    s.threads = threads;
    solver::Solution best;
    seconds = std::numeric_limits<double>::infinity();
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      solver::Solution sol = solver::solve(scene, h, s, engine);
      seconds = std::min(seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      best = std::move(sol);
    }
    return best;
  };

  solver::SolverSettings ds;
  ds.solver = solver::SolverKind::direct;
  double direct_seconds = 0;
  const solver::Solution ref = timed(ds, direct_seconds);
  std::printf("direct: %.4f s (row copies %.4f s), residual %.2e, %.1f MiB matrix\n", direct_seconds,
              ref.report.form_factor_seconds, ref.report.residual,
              double(ref.report.matrix_bytes) / (1024.0 * 1024.0));

  const double ladder[] = {1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6};
  const double targets[] = {1e-2, 1e-3, 1e-4};
  struct Row {
    std::string name;
    double t[3];
    int iters[3];
  };
  std::vector<Row> table;
  for (solver::SolverKind kind : {solver::SolverKind::progressive, solver::SolverKind::gauss_seidel,
                                  solver::SolverKind::jacobi}) {
    for (bool overshoot : {false, true}) {
      if (overshoot && kind != solver::SolverKind::progressive) continue;
      std::vector<Run> runs;
      for (double tol : ladder) {
        solver::SolverSettings s;
        s.solver = kind;
        s.tolerance = tol;
        s.overshoot = overshoot;
        double seconds = 0;
        const solver::Solution sol = timed(s, seconds);
        const Errors e = errors(h, sol, ref);
        runs.push_back({tol, seconds, sol.report.form_factor_seconds, e.power, e.max, sol.report.iterations});
        std::printf("  %-12s%s tol %.0e: %.4f s (row copies %.4f s), %6d iterations, error %.2e (max %.2e), "
                    "estimate %.2e\n",
                    solver::to_string(kind).c_str(), overshoot ? "+os" : "   ", tol, seconds,
                    sol.report.form_factor_seconds, sol.report.iterations, e.power, e.max,
                    sol.report.error_estimate);
        if (e.power < 1e-4 * 0.3) break;  // the last target is met with margin
      }
      Row row{solver::to_string(kind) + (overshoot ? " + overshoot" : ""), {0, 0, 0}, {0, 0, 0}};
      for (int k = 0; k < 3; ++k) {
        row.t[k] = std::numeric_limits<double>::infinity();
        for (const Run& r : runs)
          if (r.power_error <= targets[k] && r.seconds < row.t[k]) {
            row.t[k] = r.seconds;
            row.iters[k] = r.iterations;
          }
      }
      table.push_back(row);
    }
  }
  table.push_back({"direct", {direct_seconds, direct_seconds, direct_seconds}, {1, 1, 1}});

  std::printf("\nSolve time to a relative error (rows excluded: %.3f s more for every solver)\n",
              engine.seconds);
  std::printf("\n| solver | to 1e-2 | to 1e-3 | to 1e-4 |\n|---|---|---|---|\n");
  for (const Row& r : table) {
    std::printf("| %s |", r.name.c_str());
    for (int k = 0; k < 3; ++k) {
      if (std::isinf(r.t[k]))
        std::printf(" not reached |");
      else
        std::printf(" %.4f s (%d it) |", r.t[k], r.iters[k]);
    }
    std::printf("\n");
  }
  return 0;
}
