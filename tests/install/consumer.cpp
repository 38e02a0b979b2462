// Built against the installed package by tests/scripted/install.sh. It uses the library as an
// embedding program would: the elastic stress of a material point (header code) against its
// closed form, the return mapping of a stretched sand point, and a scene loaded and budgeted
// (library code that pulls in the Simulation with PETSc, MPI, HDF5 and METIS at link time).
// usage: consumer <scene.yaml>; prints "particles <n>" and exits 0 when every check holds.
#include <caldera/material/elasticity.hpp>
#include <caldera/material/return_mapping.hpp>
#include <caldera/scene/scene.hpp>
#include <caldera/sim/simulation.hpp>

#include <cmath>
#include <cstdio>

namespace cal = caldera;  // not `using namespace`: PETSc's Vec and Mat would clash

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  int failed = 0;
  auto expect = [&](const char* what, double got, double want) {
    const bool ok = std::abs(got - want) <= 1e-12 * std::max(1.0, std::abs(want));
    std::printf("%s %s: %.17g (expected %.17g)\n", ok ? "ok" : "FAIL", what, got, want);
    failed += !ok;
  };
  // Neo-Hookean, uniaxial stretch 1.1: tau = mu (F F^T - I) + lambda ln J I.
  const cal::Elasticity e{cal::Model::NeoHookean, 1e5, 2e5};
  cal::Mat<3> F = cal::Mat<3>::Identity();
  F(0, 0) = 1.1;
  const cal::Mat<3> tau = cal::kirchhoff<3>(e, F);
  expect("tau_xx", tau(0, 0), 1e5 * (1.21 - 1) + 2e5 * std::log(1.1));
  expect("tau_yy", tau(1, 1), 2e5 * std::log(1.1));
  expect("tau_xy", tau(0, 1), 0);
  // Cohesionless sand stretched in every direction returns to the stress-free tip.
  cal::DruckerPrager dp;
  dp.alpha = 0.3;
  const cal::Elasticity sand{cal::Model::StvkHencky, 1e5, 1e5};
  const cal::Projection<3> pr = cal::projectPrincipal<3>(sand, dp, cal::Vec<3>(0.01, 0.02, 0.03), 0.0);
  std::printf("%s stretched sand: %s\n", pr.kind == cal::ReturnCase::Tip ? "ok" : "FAIL", cal::caseName(pr.kind));
  failed += pr.kind != cal::ReturnCase::Tip;
  expect("tip stress", pr.tau.norm(), 0);
  const cal::Scene scene = cal::loadScene(argv[1]);
  std::printf("particles %llu\n", static_cast<unsigned long long>(cal::particleBudget(scene).particles));
  return failed ? 1 : 0;
}
