// Heat's numbering and geometry of one particle configuration (docs/heat.md, "The
// discretisation"): per particle m_p c_p, kappa_p V_p, the fixed-region temperature and the heat
// stencil's block; per local node the thermal mass M_i, H's diagonal, the heat input, the node
// state (inactive / free / prescribed) with its prescribed value, the global number of the free
// nodes (contiguous per rank, ghosts learn it from their owners), and the lifting H_FD theta_D.
#pragma once
#include "core/petsc_check.hpp"
#include "grid/block_grid.hpp"
#include "heat/heat_coefficients.hpp"
#include "heat/heat_conduction.hpp"
#include "heat/heat_kernels.hpp"
#include "heat/heat_operator.hpp"
#include "heat/heat_stencil.hpp"
#include "heat/heat_stiffness.hpp"
#include "heat/heat_transfer.hpp"
#include "transfer/stencil.hpp"

#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace caldera {

template <int D>
bool insideBox(const Vec<D>& x, const Vector& lo, const Vector& hi) {
  for (int a = 0; a < D; ++a)
    if (x[a] < lo[a] || x[a] > hi[a]) return false;
  return true;
}

template <int D>
struct HeatGeometry {
  // What it was built for.
  const BlockGrid<D>* grid = nullptr;
  std::size_t L = 0, O = 0, np = 0;
  bool built = false;

  // Per particle: m_p c_p, kappa_p V_p, fixed region temperature (NaN if none), the local block of
  // the heat stencil's base node.
  std::vector<double> mc, kv, fixedT;
  std::vector<int> hblock;
  // Per local node.
  std::vector<double> M, Hdiag, source, prescribed, gid;
  std::vector<int> state;
  std::vector<double> lift;  // (H_FD theta_D) on owned nodes
  bool hasPrescribed = false;
  // Unknowns: owned free nodes, numbered first .. first + nLocal - 1.
  std::vector<PetscInt> freeOwned;
  PetscInt nLocal = 0, nGlobal = 0, first = 0;
  std::vector<double> work, work2;  // scratch

  // Built for this grid and this many particles (a grid re-activated since has other node counts,
  // or the caller says the particles moved).
  bool builtFor(const BlockGrid<D>& g, std::size_t particleCount) const {
    return built && grid == &g && L == g.localNodes() && O == g.ownedNodes() && np == particleCount;
  }

  HeatParticles<D> particles(const Vec<D>* x) const { return {x, hblock.data(), mc.data(), fixedT.data(), np}; }

  // H in on local nodes (in valid on ghosts; out summed onto owners).
  template <class K>
  void applyH(const Vec<D>* x, const double* in, double* out) const {
    heatKernels<D, K>().applyConductivity(*grid, particles(x), kv.data(), state, in, out);
  }

  // Global lattice index of local node i, i + n_x (j + n_y k): independent of the rank count.
  std::int64_t globalNode(std::size_t i) const {
    const IVec<D> c = grid->nodeCoords(i);
    std::int64_t k = 0;
    for (int a = D - 1; a >= 0; --a) k = k * grid->lattice().nodes[a] + c[a];
    return k;
  }

  // P2G of [M_i, fixed mass, fixed mass * theta, H_ii, heat input] -> halo sum -> node states ->
  // numbering -> ghosts learn it -> lifting. Collective.
  template <class K>
  void build(MPI_Comm comm, const HeatSetup& setup, const std::vector<HeatCoefficients>& coefficients,
             const Particles<D>& P, FieldId T, std::optional<FieldId> F, int gridWidth, const BlockGrid<D>& g) {
    grid = &g;
    L = g.localNodes();
    O = g.ownedNodes();
    np = P.size();
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    const double* m = P.data(P.mass);
    const double* V0 = P.data(P.volume0);
    const Mat<D>* Fp = P.template asIf<Mat<D>>(F);
    const double* tp = P.data(T);
    const std::int64_t* material = P.integers(P.material);
    hblock = stencilBlocks<D>(g, xp, np, gridWidth, K::width);
    const int* block = hblock.data();

    // Per-particle coefficients at theta_p. V_p = det(F) V0 when mechanics deforms the body.
    mc.resize(np);
    kv.resize(np);
    fixedT.assign(np, std::numeric_limits<double>::quiet_NaN());
    std::vector<double> Vp(np), input(np, 0.0);
    for (std::size_t p = 0; p < np; ++p) {
      const HeatCoefficients& k = coefficients.at(static_cast<int>(material[p]));
      Vp[p] = Fp ? Fp[p].determinant() * V0[p] : V0[p];
      mc[p] = m[p] * k.specificHeat(tp[p]);
      kv[p] = k.conductivity(tp[p]) * Vp[p];
      for (const auto& r : setup.heat.fixed)
        if (insideBox<D>(xp[p], r.lower, r.upper)) fixedT[p] = r.temperature;
      for (const auto& s : setup.heat.sources)
        if (insideBox<D>(xp[p], s.lower, s.upper)) input[p] += s.power_density * Vp[p];
    }
    // Wall fluxes enter through the outermost particle layer facing the wall: a particle of
    // spacing s_p = V_p^(1/D) whose centre lies within s_p of the body's face gets eta * V_p / s_p
    // (its face area), spread by its own weights: h_i = sum_p N_i eta a_p.
    for (int w = 0; w < 2 * D; ++w) {
      const auto& flux = setup.walls[w].heat_flux;
      if (!flux || *flux == 0) continue;
      const int a = w / 2;
      const bool upper = w % 2;
      double face = upper ? -std::numeric_limits<double>::max() : std::numeric_limits<double>::max();
      for (std::size_t p = 0; p < np; ++p) {
        const double s = std::pow(Vp[p], 1.0 / D);
        face = upper ? std::max(face, xp[p][a] + 0.5 * s) : std::min(face, xp[p][a] - 0.5 * s);
      }
      CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &face, 1, MPI_DOUBLE, upper ? MPI_MAX : MPI_MIN, comm));
      for (std::size_t p = 0; p < np; ++p) {
        const double s = std::pow(Vp[p], 1.0 / D);
        const bool layer = upper ? xp[p][a] > face - s : xp[p][a] < face + s;
        if (layer) input[p] += *flux * Vp[p] / s;
      }
    }

    // P2G of [M, fixed mass, fixed mass * theta, H_ii, heat input].
    constexpr int C = 5;
    work.assign(L * C, 0.0);
    Stencil<D, K> st;
    for (std::size_t p = 0; p < np; ++p) {
      st.compute(g, xp[p], block[p]);
      const bool fixed = !std::isnan(fixedT[p]);
      for (int s = 0; s < st.size; ++s) {
        double* n = work.data() + static_cast<std::size_t>(st.node[s]) * C;
        const double w = st.weight[s];
        n[0] += w * mc[p];
        if (fixed) {
          n[1] += w * mc[p];
          n[2] += w * mc[p] * fixedT[p];
        }
        if constexpr (K::mls) n[3] += kv[p] * st.gradient[s].squaredNorm();
        else n[3] += kv[p] * lumpedEntry<D>(st, s, s, g.lattice().dx);
        n[4] += w * input[p];
      }
    }
    g.sumGhostsToOwners(work.data(), C);

    // Node states on owned nodes; prescribed temperatures from walls first, then fixed regions
    // (a node is held when fixed particles carry at least half of its thermal mass).
    M.assign(L, 0.0);
    Hdiag.assign(L, 0.0);
    source.assign(L, 0.0);
    state.assign(L, kInactive);
    prescribed.assign(L, 0.0);
    const auto& lat = g.lattice();
    const int layer = setup.boundary_cells;
    freeOwned.clear();
    int anyPrescribed = 0;
    for (std::size_t i = 0; i < O; ++i) {
      const double* n = work.data() + i * C;
      M[i] = n[0];
      Hdiag[i] = n[3];
      source[i] = n[4];
      if (!(n[0] > 0)) continue;
      state[i] = kFree;
      const IVec<D> c = g.nodeCoords(i);
      for (int a = 0; a < D && state[i] == kFree; ++a) {
        const auto& lo = setup.walls[2 * a].temperature;
        const auto& hi = setup.walls[2 * a + 1].temperature;
        if (lo && c[a] < layer) { state[i] = kPrescribed; prescribed[i] = *lo; }
        else if (hi && c[a] > lat.nodes[a] - 1 - layer) { state[i] = kPrescribed; prescribed[i] = *hi; }
      }
      if (state[i] == kFree && n[1] >= 0.5 * n[0]) {
        state[i] = kPrescribed;
        prescribed[i] = n[2] / n[1];
      }
      if (state[i] == kFree) freeOwned.push_back(static_cast<PetscInt>(i));
      else anyPrescribed = 1;
    }
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &anyPrescribed, 1, MPI_INT, MPI_MAX, comm));
    hasPrescribed = anyPrescribed;
    nLocal = static_cast<PetscInt>(freeOwned.size());
    first = 0;
    CALDERA_MPI(MPI_Exscan(&nLocal, &first, 1, MPIU_INT, MPI_SUM, comm));
    int rank = 0;
    CALDERA_MPI(MPI_Comm_rank(comm, &rank));
    if (rank == 0) first = 0;
    CALDERA_MPI(MPI_Allreduce(&nLocal, &nGlobal, 1, MPIU_INT, MPI_SUM, comm));

    // Ghosts learn state, prescribed value, thermal mass and global id from their owners.
    constexpr int G = 4;
    work.assign(L * G, 0.0);
    for (std::size_t i = 0; i < O; ++i) {
      work[i * G + 0] = state[i];
      work[i * G + 1] = prescribed[i];
      work[i * G + 2] = M[i];
      work[i * G + 3] = -1;
    }
    for (PetscInt k = 0; k < nLocal; ++k) work[freeOwned[k] * G + 3] = static_cast<double>(first + k);
    g.copyOwnersToGhosts(work.data(), G);
    gid.assign(L, -1);
    for (std::size_t i = 0; i < L; ++i) {
      state[i] = static_cast<int>(work[i * G + 0]);
      prescribed[i] = work[i * G + 1];
      M[i] = work[i * G + 2];
      gid[i] = work[i * G + 3];
    }

    // Lifting of the prescribed values: (H theta_D) restricted to free rows, cached.
    lift.assign(O, 0.0);
    if (hasPrescribed) {
      work2.assign(L, 0.0);
      for (std::size_t i = 0; i < L; ++i)
        if (state[i] == kPrescribed) work2[i] = prescribed[i];
      heatKernels<D, K>().applyConductivity(g, particles(xp), kv.data(), state, work2.data(), work.data());
      for (std::size_t i = 0; i < O; ++i) lift[i] = state[i] == kFree ? work[i] : 0.0;
    }
    built = true;
  }
};

}  // namespace caldera
