#include <stdexcept>

#include "hemicube.h"
#include "rad/solver/form_factors.h"

namespace rad::solver {

FormFactorMethod parse_form_factor_method(const std::string& name) {
  if (name == "raycast") return FormFactorMethod::raycast;
  if (name == "hemicube") return FormFactorMethod::hemicube;
  throw std::invalid_argument("unknown form-factor method '" + name + "' (use raycast or hemicube)");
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
    return patch_row(h_, vis_, patch, s_.visibility_rays, s_.seed, s_.quadrature_tolerance);
  }
  uint64_t rays_cast() const override { return vis_.rays_cast(); }
  const Visibility& visibility() const override { return vis_; }
  FormFactorMethod method() const override { return FormFactorMethod::raycast; }

 private:
  const meshing::Hierarchy& h_;
  FormFactorSettings s_;
  Visibility vis_;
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
