// Heat's particle-grid transfers (docs/heat.md, "Node temperature" and "Affine transfer"): the P2G
// of the energy and the G2P of the temperature (PIC/FLIP/blend/affine), and the affine transfer's
// two extra grid passes: the gradients of freshly seeded particles, and the sweep that fits the
// nodal field to theta_p. Free functions over a view of the particles, so they need no solver.
#pragma once
#include "grid/block_grid.hpp"
#include "transfer/stencil.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace caldera {

// Node states after heat's geometry pass.
enum HeatNodeState : int { kInactive = -1, kFree = 0, kPrescribed = 1 };

template <int D>
struct HeatParticles {  // what the transfers read of the particles
  const Vec<D>* x;
  const int* block;      // local block of the heat stencil's base node
  const double* mc;      // m_p c_p (heat capacity, J/K)
  const double* fixedT;  // a fixed region's temperature, NaN if none
  std::size_t np;
};

// Seeded particles know no gradient: at step 0 it is taken from a plain P2G of theta_p, so the
// first affine P2G of a smooth field is not the plain P2G's O(dx^2) smoothing. (A run restarted
// at step 0 repeats this on the same state: the same result.) M: nodal heat capacity (owned).
template <int D, class K>
void estimateAffineGradients(const BlockGrid<D>& g, const HeatParticles<D>& P, const std::vector<double>& M,
                             const std::vector<int>& state, const double* tp, Vec<D>* grad, std::vector<double>& work) {
  const std::size_t L = g.localNodes(), O = g.ownedNodes();
  Stencil<D, K> st;
  work.assign(L, 0.0);
  for (std::size_t p = 0; p < P.np; ++p) {
    st.compute(g, P.x[p], P.block[p]);
    for (int s = 0; s < st.size; ++s) work[st.node[s]] += st.weight[s] * P.mc[p] * tp[p];
  }
  g.sumGhostsToOwners(work.data(), 1);
  for (std::size_t i = 0; i < O; ++i) work[i] = M[i] > 0 ? work[i] / M[i] : 0.0;
  g.copyOwnersToGhosts(work.data(), 1);
  for (std::size_t p = 0; p < P.np; ++p) {
    st.compute(g, P.x[p], P.block[p]);
    Vec<D> gp = Vec<D>::Zero();
    if (P.mc[p] > 0 && std::isnan(P.fixedT[p]))
      for (int s = 0; s < st.size; ++s)
        if (state[st.node[s]] != kInactive) gp += (work[st.node[s]] - tp[p]) * st.gradient[s];
    grad[p] = gp;
  }
}

// FLIP keeps on the particles whatever theta_p - interp(theta_i) the P2G leaves, for ever. One sweep
// theta_i += P2G(theta_p - interp(theta_i)) (one Jacobi step, with the lumped mass, towards the
// least-squares fit of theta_p by interpolated nodal values) removes most of that residual's
// smooth part. Energy: FLIP moves only increments, so the particles' sum m c theta does not
// depend on theta_i^n. theta: owned nodes valid. Collective.
template <int D, class K>
void projectOnGrid(const BlockGrid<D>& g, const HeatParticles<D>& P, const double* tp, const std::vector<double>& M,
                   std::vector<double>& theta, std::vector<double>& work, std::vector<double>& work2) {
  const std::size_t L = g.localNodes(), O = g.ownedNodes();
  Stencil<D, K, false> st;
  work2.assign(L, 0.0);
  std::copy(theta.begin(), theta.begin() + O, work2.begin());
  g.copyOwnersToGhosts(work2.data(), 1);
  work.assign(L, 0.0);
  for (std::size_t p = 0; p < P.np; ++p) {
    if (!(P.mc[p] > 0)) continue;
    st.compute(g, P.x[p], P.block[p]);
    double interp = 0;
    for (int s = 0; s < st.size; ++s) interp += st.weight[s] * work2[st.node[s]];
    const double r = P.mc[p] * (tp[p] - interp);
    for (int s = 0; s < st.size; ++s) work[st.node[s]] += st.weight[s] * r;
  }
  g.sumGhostsToOwners(work.data(), 1);
  for (std::size_t i = 0; i < O; ++i)
    if (M[i] > 0) theta[i] += work[i] / M[i];
}

// P2G of the energy, summed onto the owners: per local node [sum N m c t_p] or, with prev,
// [sum N m c t_p, sum N m c prev_p] (BDF2's theta^{n-1} after a rebuild). t_p is theta_p - last_p
// when the nodal state persists (last: theta_p at our last G2P, so only what other effects did
// since then), the affine theta_p + grad theta_p . (x_i - x_p) (grad), or theta_p. Affine: sum_i
// N_i (x_i - x_p) = 0, so the energy sum_i M_i theta_i is sum_p m c theta_p whatever the gradients.
template <int D, class K>
void energyToGrid(const BlockGrid<D>& g, const HeatParticles<D>& P, const double* tp, const double* last,
                  const Vec<D>* grad, const double* prev, std::vector<double>& work) {
  const int C = prev ? 2 : 1;
  Stencil<D, K> st;
  work.assign(g.localNodes() * C, 0.0);
  for (std::size_t p = 0; p < P.np; ++p) {
    st.compute(g, P.x[p], P.block[p]);
    for (int s = 0; s < st.size; ++s) {
      double* n = work.data() + static_cast<std::size_t>(st.node[s]) * C;
      const double t = last ? tp[p] - last[p] : grad ? tp[p] + grad[p].dot(st.offset[s]) : tp[p];
      n[0] += st.weight[s] * P.mc[p] * t;
      if (prev) n[1] += st.weight[s] * P.mc[p] * prev[p];
    }
  }
  g.sumGhostsToOwners(work.data(), C);
}

// G2P from nodes = [theta_i^n, theta_i^{n+1}] per local node (ghosts valid): a blend of FLIP
// (theta_p += sum N (theta^{n+1} - theta^n)) and PIC (sum N theta^{n+1}) with weight flipWeight;
// fixed particles take their region's temperature. prev (BDF2) receives theta_p^n. The affine
// transfer's grad (if given) becomes sum grad Phi_i (theta_i - theta_p) with the operator's
// grad Phi (MLS, or the hat gradient for linear); subtracting theta_p makes nodes outside the body
// (inactive) count as theta_p instead of 0.
template <int D, class K>
void temperatureToParticles(const BlockGrid<D>& g, const HeatParticles<D>& P, const std::vector<int>& state,
                            const double* nodes, double flipWeight, double* tp, double* prev, Vec<D>* grad) {
  Stencil<D, K> st;
  for (std::size_t p = 0; p < P.np; ++p) {
    st.compute(g, P.x[p], P.block[p]);
    double pic = 0, inc = 0, wsum = 0;
    for (int s = 0; s < st.size; ++s) {
      const int i = st.node[s];
      if (state[i] == kInactive) continue;
      const double w = st.weight[s];
      pic += w * nodes[2 * i + 1];
      inc += w * (nodes[2 * i + 1] - nodes[2 * i]);
      wsum += w;
    }
    if (prev) prev[p] = tp[p];
    if (!std::isnan(P.fixedT[p])) {
      tp[p] = P.fixedT[p];
      if (grad) grad[p].setZero();
      continue;
    }
    if (!(wsum > 0)) {  // no thermal mass around (c = 0): keep the temperature
      if (grad) grad[p].setZero();
      continue;
    }
    tp[p] = flipWeight * (tp[p] + inc) + (1 - flipWeight) * pic / wsum;
    if (grad) {
      Vec<D> gp = Vec<D>::Zero();
      for (int s = 0; s < st.size; ++s)
        if (state[st.node[s]] != kInactive) gp += (nodes[2 * st.node[s] + 1] - tp[p]) * st.gradient[s];
      grad[p] = gp;
    }
  }
}

}  // namespace caldera
