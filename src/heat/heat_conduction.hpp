// The heat effect (spec section 1): implicit conduction on the MLS-MPM grid, solved with PETSc.
// One advance() is a whole heat step on the current particle positions: P2G of thermal mass and
// energy, halo sum, assembly of M/dt + H (or its matrix-free action), KSP solve, halo copy, G2P of
// temperature. Mat, Vec and KSP are created once and reused; the pattern is reused while it holds.
#pragma once
#include "grid/block_grid.hpp"
#include "heat/heat_history.hpp"
#include "scene/scene.hpp"
#include "particles/particles.hpp"

#include <petscksp.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace caldera {

struct HeatStepReport {
  int iterations = 0;        // KSP iterations of this step
  double residual = 0;       // final residual norm
  int unknowns = 0;          // global number of nodes with M_i > 0
  bool reassembled = false;  // false when the matrix (and preconditioner) were reused
  bool matrix_free = false;  // the operator of this solve was the MATSHELL
  long clipped = 0;          // particles the temperature limiter held inside the bounds
  double assemble_seconds = 0, setup_seconds = 0, solve_seconds = 0;
};

// What heat reads of a scene: its own spec, the materials (rho, kappa, c and their tables), the
// walls' heat conditions with the band they hold, and the kernel the grid is activated for.
struct HeatSetup {
  HeatSpec heat;
  std::vector<MaterialSpec> materials;
  std::array<WallSpec, 6> walls;
  int boundary_cells = 1;
  KernelOrder gridKernel = KernelOrder::Quadratic;
  static HeatSetup of(const Scene& s) { return {s.heat, s.materials, s.walls, s.boundary_cells, s.kernel}; }
};

template <int D>
class HeatConduction {
 public:
  // `temperature` is the particle field holding theta_p (K), already seeded. `deformation` is the
  // deformation gradient F_p when mechanics deforms the body (V_p = det(F_p) V_p^0), or none (V_p^0).
  // The grid must be activated for setup.gridKernel's stencil; heat uses setup.heat.kernel (no
  // wider). Options prefix: "heat_".
  HeatConduction(MPI_Comm comm, const HeatSetup& setup, Particles<D>& particles, FieldId temperature,
                 std::optional<FieldId> deformation = std::nullopt);
  ~HeatConduction();

  // Advances the particle temperatures by dt. `moved` tells whether particles moved since the last
  // call (a heat-only scene passes false after the first step, so the matrix is assembled once).
  // Throws NumericalError naming the KSP reason, the step and the residual history if the solve fails.
  HeatStepReport advance(const BlockGrid<D>& grid, double dt, long step, bool moved);

  // Total thermal energy sum_p m_p e(theta_p) over all ranks (e = int_0^theta c, c theta for a constant c).
  double thermalEnergy() const;

  // The state carried to the next step, gathered on rank 0 (nodes ascending; other ranks get the
  // scalars only). Collective. `moved`: whether particles moved since the last advance() (what the
  // next advance() will be told); the nodal part is stored only when they did not. restoreHistory()
  // takes it on every rank (all nodes); the nodal part is used by the first advance() if that one
  // does not move the particles, as the uninterrupted run would have reused it.
  HeatHistory history(bool moved) const;
  void restoreHistory(const HeatHistory& h);

  // For tests and benchmarks. Builds the geometry for `grid` (as advance() with moved = true would)
  // and returns the operator coefM * M/dt + coefH * H on the free nodes: an MPIAIJ matrix, or the
  // MATSHELL with heat.operator = matrix_free. Owned by this object, valid until the next call.
  ::Mat operatorMatrix(const BlockGrid<D>& grid, double coefM, double coefH, double dt);
  // The free unknowns owned by this rank after the last geometry: global row, node coordinates, M_i.
  struct Unknown {
    PetscInt row;
    IVec<D> node;
    double thermalMass;
  };
  std::vector<Unknown> unknowns() const;
  KSP solver() const;  // the "-heat_" KSP
  // Which operator the solves use, for heat.operator = auto the measured costs that chose it, and
  // how many solves of this run (since construction, not since the start of a restarted run)
  // used each operator.
  std::string operatorSummary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace caldera
