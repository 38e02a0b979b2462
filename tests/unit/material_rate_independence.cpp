// The constant-friction return mapping is rate independent: a deformation path cut into 20, 200 or
// 2000 steps ends at the same stress. Nothing in it acts per step (no hardening, no volume
// correction, no cohesion from a plastic volume), so the time-step dependence of the column
// collapse's run-out is not the plasticity's (docs/sand.md, "Validation", "The time step").
//   - triaxial compression at a confining pressure (coaxial: principal axes fixed), 2D and 3D,
//     StVK-Hencky and unilateral quartic: the final principal stresses agree to 1e-9;
//   - confined simple shear (a table path, the axes rotate): the principal stresses agree to 1e-8,
//     and the stress tensor converges at first order in the step (the elastic state's rotation is
//     integrated step by step), so its 200-step error is about 10x its 2000-step error.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "material/point_path.hpp"

using namespace caldera;

namespace {

PathOptions sand(Model m, int dim) {
  PathOptions o;
  o.elasticity = {m, 3.85e6, 5.77e6};  // E = 10 MPa, nu = 0.3
  o.yield = DruckerPrager::fromFrictionAngle(30, dim == 2 ? FrictionMatch::PlaneStrain : FrictionMatch::Compression);
  o.dim = dim;
  return o;
}

double scale(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += std::abs(x);
  return s;
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d += std::abs(a[i] - b[i]);
  return d;
}

}  // namespace

TEST(MaterialRateIndependence, TriaxialEndsAtTheSameStressWhateverTheSteps) {
  for (int dim : {2, 3})
    for (Model m : {Model::StvkHencky, Model::UnilateralQuartic}) {
      std::vector<std::vector<double>> ends;
      for (int steps : {20, 200, 2000}) {
        PathOptions o = sand(m, dim);
        o.path = PathKind::Triaxial;
        o.confining_pressure = 1e4;
        o.max_strain = 0.1;
        o.steps = steps;
        const auto rec = runPath(o);
        ASSERT_EQ(rec.back().kind, 2) << "the path must end on the cone (projected)";
        ends.push_back(rec.back().principal);
      }
      for (const auto& e : ends)
        EXPECT_LE(distance(e, ends[0]), 1e-9 * scale(ends[0])) << modelName(m) << " " << dim << "D";
    }
}

TEST(MaterialRateIndependence, ConfinedShearConvergesInTheStep) {
  for (int dim : {2, 3}) {
    std::vector<std::vector<double>> principal, tau;
    for (int steps : {20, 200, 2000}) {
      // a 0.1 % isotropic compression, then simple shear to gamma = 0.5 at that volume
      PathOptions o = sand(Model::StvkHencky, dim);
      o.path = PathKind::Table;
      const double c = 0.999;
      for (int k = 0; k <= steps; ++k) {
        std::vector<double> F(dim * dim, 0.0);
        for (int a = 0; a < dim; ++a) F[a * dim + a] = c;
        F[1] = 0.5 * c * k / steps;
        o.table.push_back(F);
      }
      const auto rec = runPath(o);
      ASSERT_EQ(rec.back().kind, 2) << "the path must end on the cone (projected)";
      principal.push_back(rec.back().principal);
      tau.push_back(rec.back().tau);
    }
    for (const auto& p : principal) EXPECT_LE(distance(p, principal[0]), 1e-8 * scale(principal[0])) << dim << "D";
    const double coarse = distance(tau[0], tau[2]), medium = distance(tau[1], tau[2]);
    std::printf("%dD confined shear: |tau(20) - tau(2000)| %.3e, |tau(200) - tau(2000)| %.3e (of %.3e)\n", dim,
                coarse, medium, scale(tau[2]));
    EXPECT_GT(coarse, 0) << "the axes rotate: the stress tensor does depend on the steps at first order";
    EXPECT_LT(medium, 0.15 * coarse) << "first order in the step";
    EXPECT_LT(coarse, 0.02 * scale(tau[2]));
  }
}
