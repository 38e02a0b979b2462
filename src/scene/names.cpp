// The names scenes use for each enum, in enum order (scene.hpp): the schema's allowed values,
// describe() and the messages all read them.
#include <cstddef>

#include "core/error.hpp"
#include "scene/scene.hpp"

namespace caldera {

namespace {

template <class E>
const char* nameIn(const std::vector<std::string>& names, E e) {
  return names.at(static_cast<std::size_t>(e)).c_str();
}

}  // namespace

const std::vector<std::string>& kernelNames() {
  static const std::vector<std::string> names = {"linear", "quadratic", "cubic"};
  return names;
}
const char* kernelName(KernelOrder k) { return kernelNames().at(static_cast<std::size_t>(k) - 1).c_str(); }

const char* effectName(Effect e) { return effectNames().at(static_cast<std::size_t>(e)).c_str(); }

const std::vector<std::string>& effectNames() {
  static const std::vector<std::string> names = {"mechanics",         "gravity",        "plasticity",
                                                 "heat",              "phase_change",   "thermal_expansion",
                                                 "plastic_heating"};
  return names;
}

const std::vector<std::string>& modelNames() {
  static const std::vector<std::string> names = {"fixed_corotated", "neo_hookean", "stvk_hencky", "quartic",
                                                 "unilateral_quartic"};
  return names;
}
const char* modelName(Model m) { return nameIn(modelNames(), m); }

Model parseHenckyModel(const std::string& name) {
  const auto& names = modelNames();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (name == names[i] && isHencky(static_cast<Model>(i))) return static_cast<Model>(i);
  throw InputError("unknown plastic model '" + name + "' (allowed: " + henckyModelNames(", ") + ")");
}

std::string henckyModelNames(const std::string& separator) {
  std::string s;
  for (std::size_t i = 0; i < modelNames().size(); ++i)
    if (isHencky(static_cast<Model>(i))) s += (s.empty() ? "" : separator) + modelNames()[i];
  return s;
}

const std::vector<std::string>& frictionLawNames() {
  static const std::vector<std::string> names = {"constant", "mu_of_I"};
  return names;
}

const std::vector<std::string>& frictionMatchNames() {
  static const std::vector<std::string> names = {"plane_strain", "compression", "extension", "inscribed"};
  return names;
}
const char* frictionMatchName(FrictionMatch m) { return nameIn(frictionMatchNames(), m); }
std::vector<std::string> frictionMatchNames(int dimension) {
  if (dimension == 2) return {frictionMatchName(FrictionMatch::PlaneStrain), frictionMatchName(FrictionMatch::Compression)};
  return {frictionMatchName(FrictionMatch::Compression), frictionMatchName(FrictionMatch::Extension),
          frictionMatchName(FrictionMatch::Inscribed)};
}
FrictionMatch defaultFrictionMatch(int dimension) {
  return dimension == 2 ? FrictionMatch::PlaneStrain : FrictionMatch::Compression;
}

const std::vector<std::string>& shapeNames() {
  static const std::vector<std::string> names = {"box", "sphere", "file"};
  return names;
}
const char* shapeName(Shape s) { return nameIn(shapeNames(), s); }

const std::vector<std::string>& heatIntegratorNames() {
  static const std::vector<std::string> names = {"backward_euler", "bdf2", "crank_nicolson"};
  return names;
}
const char* heatIntegratorName(HeatIntegrator i) { return nameIn(heatIntegratorNames(), i); }

const std::vector<std::string>& heatTransferNames() {
  static const std::vector<std::string> names = {"pic", "flip", "blend", "affine"};
  return names;
}
const char* heatTransferName(HeatTransfer t) { return nameIn(heatTransferNames(), t); }

const std::vector<std::string>& heatOperatorNames() {
  static const std::vector<std::string> names = {"auto", "assembled", "matrix_free"};
  return names;
}
const char* heatOperatorName(HeatOperator o) { return nameIn(heatOperatorNames(), o); }

const std::vector<std::string>& momentumIntegrationNames() {
  static const std::vector<std::string> names = {"explicit", "implicit"};
  return names;
}
const char* momentumIntegrationName(MomentumIntegration i) { return nameIn(momentumIntegrationNames(), i); }

const std::vector<std::string>& hessianFormNames() {
  static const std::vector<std::string> names = {"matrix_free", "assembled"};
  return names;
}
const char* hessianFormName(HessianForm h) { return nameIn(hessianFormNames(), h); }

const std::vector<std::string>& partitionerNames() {
  static const std::vector<std::string> names = {"sfc", "metis"};
  return names;
}
const char* partitionerName(Partitioner p) { return nameIn(partitionerNames(), p); }

const char* frictionLawName(FrictionLaw l) { return nameIn(frictionLawNames(), l); }

const std::vector<std::string>& wallTypeNames() {
  static const std::vector<std::string> names = {"sticky", "slip", "separating"};
  return names;
}
const char* wallTypeName(WallType t) { return nameIn(wallTypeNames(), t); }

const std::vector<std::string>& wallNames() {
  static const std::vector<std::string> names = {"x_lower", "x_upper", "y_lower", "y_upper", "z_lower", "z_upper"};
  return names;
}

}  // namespace caldera
