// PETSc objects are owned (core/petsc_handle.hpp): the heat solver's KSP and the implicit
// integrator's SNES do not outlive a constructor that throws on a refused -heat_ or -momentum_
// option, and a handle destroys what it holds when it
// goes, when it is given a new object and when it is reset. Live objects are counted through
// PETSc's public object hooks (tests/support/petsc_objects.hpp).
#include "core/error.hpp"
#include "core/petsc_handle.hpp"
#include "heat/heat_solver.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <petscksp.h>

#include "../support/petsc_objects.hpp"

namespace caldera {
namespace {

using testing::countPetscObjects;
using testing::petscLive;

// Constructs a heat solver under one -heat_ option; returns whether it threw InputError.
bool refusedWith(const char* option, const char* value) {
  PetscOptionsSetValue(nullptr, option, value);
  PetscPushErrorHandler(quietPetscErrors, nullptr);  // the error reaches us as the exception
  bool refused = false;
  try {
    HeatSolver<2> solver(PETSC_COMM_WORLD, 2);
  } catch (const InputError&) {
    refused = true;
  }
  PetscPopErrorHandler();
  PetscOptionsClearValue(nullptr, option);
  return refused;
}

TEST(PetscOwnership, RefusedHeatOptionsLeakNoKsp) {
  countPetscObjects();
  const long ksp0 = petscLive(KSP_CLASSID), pc0 = petscLive(PC_CLASSID);
  // Refused by checkKspTolerances, after KSPSetFromOptions: the KSP and its PC exist by then.
  EXPECT_TRUE(refusedWith("-heat_ksp_rtol", "2"));
  EXPECT_TRUE(refusedWith("-heat_ksp_max_it", "0"));
  // Refused by KSPSetFromOptions itself.
  EXPECT_TRUE(refusedWith("-heat_ksp_type", "notakrylov"));
  EXPECT_EQ(petscLive(KSP_CLASSID), ksp0);
  EXPECT_EQ(petscLive(PC_CLASSID), pc0);
  // Positive control: a solver that is built holds one KSP while it lives.
  {
    HeatSolver<2> solver(PETSC_COMM_WORLD, 2);
    EXPECT_EQ(petscLive(KSP_CLASSID), ksp0 + 1);
  }
  EXPECT_EQ(petscLive(KSP_CLASSID), ksp0);
}

// The implicit integrator's SNES is made in the Simulation's constructor; a refused -momentum_
// option (a multigrid preconditioner on the matrix-free Hessian) throws there.
TEST(PetscOwnership, RefusedMomentumOptionsLeakNoSnes) {
  countPetscObjects();
  const long snes0 = petscLive(SNES_CLASSID), ksp0 = petscLive(KSP_CLASSID);
  const Scene s = parseScene("dimension: 2\ndomain: {lower: [0, 0], upper: [1, 1], dx: 0.1}\n"
                             "time: {end: 1, integrator: implicit}\neffects: [mechanics]\n"
                             "materials: [{name: m, model: fixed_corotated, density: 1, mu: 1, lambda: 1}]\n"
                             "bodies: [{shape: box, lower: [0.3, 0.3], upper: [0.6, 0.6], material: m}]\n"
                             "output: {write: false}\n",
                             "implicit.yaml");
  PetscOptionsSetValue(nullptr, "-momentum_pc_type", "gamg");
  EXPECT_THROW(Simulation<2>(PETSC_COMM_WORLD, s), InputError);
  PetscOptionsClearValue(nullptr, "-momentum_pc_type");
  EXPECT_EQ(petscLive(SNES_CLASSID), snes0);
  EXPECT_EQ(petscLive(KSP_CLASSID), ksp0);
  {
    Simulation<2> sim(PETSC_COMM_WORLD, s);  // positive control: it holds its SNES while it lives
    EXPECT_EQ(petscLive(SNES_CLASSID), snes0 + 1);
  }
  EXPECT_EQ(petscLive(SNES_CLASSID), snes0);
}

TEST(PetscOwnership, HandleDestroysWhatItHolds) {
  countPetscObjects();
  const long vec0 = petscLive(VEC_CLASSID);
  {
    VecHandle v;
    EXPECT_EQ(VecCreateSeq(PETSC_COMM_SELF, 3, v.out()), 0);
    EXPECT_EQ(petscLive(VEC_CLASSID), vec0 + 1);
    EXPECT_EQ(VecCreateSeq(PETSC_COMM_SELF, 4, v.out()), 0);  // the first one is destroyed
    EXPECT_EQ(petscLive(VEC_CLASSID), vec0 + 1);
    PetscInt n = 0;
    EXPECT_EQ(VecGetSize(v, &n), 0);
    EXPECT_EQ(n, 4);
    VecHandle w = std::move(v);
    EXPECT_EQ(v.get(), nullptr);
    EXPECT_EQ(petscLive(VEC_CLASSID), vec0 + 1);
    w.reset();
    EXPECT_EQ(w.get(), nullptr);
    EXPECT_EQ(petscLive(VEC_CLASSID), vec0);
    EXPECT_EQ(VecCreateSeq(PETSC_COMM_SELF, 5, w.out()), 0);
  }
  EXPECT_EQ(petscLive(VEC_CLASSID), vec0);
}

}  // namespace
}  // namespace caldera
