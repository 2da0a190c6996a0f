#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "hemicube.h"
#include "rad/solver/form_factors.h"

namespace rad::solver {

FormFactorMethod parse_form_factor_method(const std::string& name) {
  if (name == "raycast") return FormFactorMethod::raycast;
  if (name == "hemicube") return FormFactorMethod::hemicube;
  throw std::invalid_argument("unknown form-factor method '" + name + "' (use raycast or hemicube)");
}

VisibilityMethod parse_visibility_method(const std::string& name) {
  if (name == "exact") return VisibilityMethod::exact;
  if (name == "rays") return VisibilityMethod::rays;
  throw std::invalid_argument("unknown visibility method '" + name + "' (use exact or rays)");
}

std::string to_string(VisibilityMethod method) {
  switch (method) {
    case VisibilityMethod::exact: return "exact";
    case VisibilityMethod::rays: return "rays";
  }
  return "unknown";
}

VisibilityMethod automatic_visibility(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy) {
  double sum = 0, area = 0;
  for (const meshing::Element& e : hierarchy.elements) {
    if (e.material < 0 || e.material >= static_cast<int>(scene.materials.size())) continue;
    const meshing::Rgb& rho = scene.materials[static_cast<size_t>(e.material)].rho;
    sum += e.area * std::max({rho.r, rho.g, rho.b});
    area += e.area;
  }
  return area > 0 && sum >= (kExactVisibilityReflectance - 1e-9) * area ? VisibilityMethod::exact
                                                                : VisibilityMethod::rays;
}

std::string to_string(FormFactorMethod method) {
  switch (method) {
    case FormFactorMethod::raycast: return "raycast";
    case FormFactorMethod::hemicube: return "hemicube";
  }
  return "unknown";
}

namespace {

class RaycastEngine final : public FormFactorEngine {
 public:
  RaycastEngine(const meshing::Hierarchy& h, const FormFactorSettings& s) : h_(h), s_(s), vis_(h) {}
  std::vector<FormFactorEntry> row(int patch) const override {
    RowVisibilityStats st;
    auto row = patch_row(h_, vis_, patch, s_.visibility_rays, s_.seed, row_quadrature_tolerance(s_), s_.visibility,
                         &st);
    const double bound = st.exact_bound + 3 * std::sqrt(st.ray_variance);
    std::lock_guard<std::mutex> lock(mutex_);
    total_.add(st);
    total_.max_row_bound = std::max(total_.max_row_bound, bound);
    ++total_.rows;
    return row;
  }
  RowVisibilityStats visibility_stats() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return total_;
  }
  uint64_t rays_cast() const override { return vis_.rays_cast(); }
  const Visibility& visibility() const override { return vis_; }
  FormFactorMethod method() const override { return FormFactorMethod::raycast; }

 private:
  const meshing::Hierarchy& h_;
  FormFactorSettings s_;
  Visibility vis_;
  mutable std::mutex mutex_;
  mutable RowVisibilityStats total_;
};

}  // namespace

std::unique_ptr<FormFactorEngine> make_form_factor_engine(const meshing::Hierarchy& hierarchy,
                                                          const FormFactorSettings& settings) {
  switch (settings.method) {
    case FormFactorMethod::raycast: return std::make_unique<RaycastEngine>(hierarchy, settings);
    case FormFactorMethod::hemicube: return detail::make_hemicube_engine(hierarchy, settings);
  }
  throw std::invalid_argument("unknown form-factor method");
}

}  // namespace rad::solver
