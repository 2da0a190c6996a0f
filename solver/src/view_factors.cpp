#include "rad/solver/view_factors.h"
#include "rad/core/csv.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <stdexcept>

#include "rad/meshing/atomic_file.h"

namespace rad::solver {

ViewFactorMatrix compute_view_factors(const meshing::Scene& scene,
                                      const meshing::Hierarchy& hierarchy,
                                      const FormFactorSettings& settings,
                                      const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const size_t ns = scene.surfaces.size();
  ViewFactorMatrix m;
  m.surfaces.reserve(ns);
  for (const auto& s : scene.surfaces) m.surfaces.push_back(s.name);
  m.area.assign(ns, 0.0);
  m.F.assign(ns, std::vector<double>(ns, 0.0));
  for (const auto& e : hierarchy.elements) {
    if (e.surface < 0 || static_cast<size_t>(e.surface) >= ns)
      throw std::invalid_argument("compute_view_factors: element surface out of range");
    m.area[static_cast<size_t>(e.surface)] += e.area;
  }
  const auto engine = make_form_factor_engine(hierarchy, settings);
  // A_p F_p(surface j) per patch, then summed per shooting surface under a lock (rows are
  // the expensive part; the sums are a few adds per entry).
  std::mutex lock;
  const int np = static_cast<int>(hierarchy.patches.size());
  std::atomic<int> done{0};
  const std::thread::id caller = std::this_thread::get_id();
  tbb::parallel_for(0, np, [&](int p) {
    const meshing::Patch& P = hierarchy.patches[static_cast<size_t>(p)];
    std::vector<double> acc(ns, 0.0);
    for (const FormFactorEntry& f : engine->row(p))
      acc[static_cast<size_t>(hierarchy.elements[static_cast<size_t>(f.element)].surface)] +=
          P.area * f.value;
    std::lock_guard<std::mutex> g(lock);
    auto& row = m.F[static_cast<size_t>(P.surface)];
    for (size_t j = 0; j < ns; ++j) row[j] += acc[j];
    const int d = ++done;
    if (progress && std::this_thread::get_id() == caller) progress(d, np);
  });
  if (progress) progress(np, np);
  for (size_t i = 0; i < ns; ++i)
    for (double& v : m.F[i]) v = m.area[i] > 0 ? v / m.area[i] : 0.0;
  m.rays_cast = engine->rays_cast();
  m.visibility = engine->visibility_stats();
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return m;
}

using core::csv_field;

ViewFactorChecks view_factor_checks(const ViewFactorMatrix& m) {
  ViewFactorChecks c;
  const size_t n = m.surfaces.size();
  bool first = true;
  double diff = 0, big = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(m.area[i] > 0)) continue;
    double s = 0;
    for (double v : m.F[i]) s += v;
    c.max_row_sum = first ? s : std::max(c.max_row_sum, s);
    c.min_row_sum = first ? s : std::min(c.min_row_sum, s);
    first = false;
    for (size_t j = i + 1; j < n; ++j) {
      const double a = m.area[i] * m.F[i][j], b = m.area[j] * m.F[j][i];
      const double hi = std::max(a, b);
      if (!(hi > 1e-9 * std::min(m.area[i], m.area[j]))) continue;
      const double e = std::abs(a - b) / hi;
      diff += std::abs(a - b);
      big += hi;
      if (e > c.max_reciprocity_error) {
        c.max_reciprocity_error = e;
        c.worst_pair[0] = m.surfaces[i];
        c.worst_pair[1] = m.surfaces[j];
      }
    }
  }
  c.weighted_reciprocity_error = big > 0 ? diff / big : 0.0;
  return c;
}

ViewFactorMatrix enclosure_corrected(const ViewFactorMatrix& m, double tolerance, int* iterations) {
  ViewFactorMatrix out = m;
  const size_t n = m.surfaces.size();
  std::vector<std::vector<double>> G(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      if (m.area[i] > 0 && m.area[j] > 0) G[i][j] = 0.5 * (m.area[i] * m.F[i][j] + m.area[j] * m.F[j][i]);
  std::vector<double> r(n, 1.0);
  int it = 0;
  for (; it < 10000; ++it) {
    double worst = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!(m.area[i] > 0)) continue;
      double s = 0;
      for (size_t j = 0; j < n; ++j) s += G[i][j];
      r[i] = s / m.area[i];
      worst = std::max(worst, std::abs(r[i] - 1));
    }
    if (worst <= tolerance) break;
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < n; ++j)
        if (G[i][j] > 0 && r[i] > 0 && r[j] > 0) G[i][j] /= std::sqrt(r[i] * r[j]);
  }
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) out.F[i][j] = m.area[i] > 0 ? G[i][j] / m.area[i] : 0.0;
  if (iterations) *iterations = it;
  return out;
}

void write_view_factors_csv(const ViewFactorMatrix& m, const std::filesystem::path& path) {
  meshing::write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << "surface,area";
    for (const auto& s : m.surfaces) out << ',' << csv_field(s);
    out << '\n';
    char buf[32];
    for (size_t i = 0; i < m.surfaces.size(); ++i) {
      out << csv_field(m.surfaces[i]);
      std::snprintf(buf, sizeof buf, ",%.9g", i < m.area.size() ? m.area[i] : 0.0);
      out << buf;
      for (size_t j = 0; j < m.surfaces.size(); ++j) {
        std::snprintf(buf, sizeof buf, ",%.9g", m.F[i][j]);
        out << buf;
      }
      out << '\n';
    }
    out.flush();
    if (!out) throw std::runtime_error("error writing " + tmp.string());
  });
}

}  // namespace rad::solver
