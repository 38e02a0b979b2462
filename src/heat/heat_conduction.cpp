// Implicit heat conduction (spec section 1): the sequence of one heat step. See
// heat_conduction.hpp and docs/heat.md.
//
// Per geometry (first call, particles moved, or kappa/c tables): HeatGeometry::build (numbering,
// node states, lifting), then HeatSolver's operator (assembled by COO or the MATSHELL), chosen per
// build for heat.operator = auto (OperatorChoice).
// Per step: P2G of energy -> theta_i^n -> right-hand side (HeatIntegratorStep) -> KSP solve ->
// G2P (PIC/FLIP/blend/affine) -> bounds (temperature_limiter.hpp).
#include "heat/heat_conduction.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"
#include "heat/heat_coefficients.hpp"
#include "heat/heat_geometry.hpp"
#include "heat/heat_integrator.hpp"
#include "heat/heat_solver.hpp"
#include "heat/heat_transfer.hpp"
#include "heat/temperature_limiter.hpp"
#include "transfer/stencil.hpp"

#include <petscksp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace caldera {

template <int D>
struct HeatConduction<D>::Impl {
  MPI_Comm comm;
  int rank = 0, ranks = 1;
  HeatSetup setup;
  Particles<D>& P;
  FieldId T;
  std::optional<FieldId> Tprev;  // theta_p^{n-1}, carried only with heat.integrator = bdf2
  std::optional<FieldId> F;      // the deformation gradient, when mechanics deforms the body
  std::optional<FieldId> gradT;  // grad theta_p, carried only with heat.transfer = affine
  int order = 1;           // heat.kernel's B-spline order
  int gridWidth = 3;       // the stencil width the grid was activated for (setup.gridKernel)
  double flipWeight = 1;   // 1 = FLIP, 0 = PIC (affine: flip_blend)
  HeatIntegrator integrator = HeatIntegrator::BackwardEuler;
  // kappa(theta), c(theta) per material, taken at theta_p at the start of each step (lagged).
  std::vector<HeatCoefficients> coefficients;
  bool kappaVaries = false, cVaries = false;  // some material has that table
  HeatOperator mode = HeatOperator::Auto;
  bool matrixFree = false;  // the operator of the current geometry
    // heat.operator = auto: each solve that builds its operator takes the one predicted cheaper from
  // the running measurement (operator_choice.hpp). A grid that does not change keeps the operator
  // it was built with (assembled, no shell can beat a reused matrix and preconditioner).
  OperatorChoice chooser;
  double operatorSeconds = 0;  // this step's build of the operator and its values
  long solvesWith[2] = {0, 0};  // solves of this run with the assembled operator, the shell

  HeatGeometry<D> geo;   // numbering and geometry of the last build
  HeatSolver<D> solver;  // Mat (or shell) and KSP, made once and reused
  std::vector<double> theta, thetaNew, work, work2;  // node temperatures and scratch

  // Time history for BDF2: the last nodal increment theta^{n+1} - theta^n on an unchanged grid.
  std::vector<double> increment;
  bool incrementValid = false;
  // FLIP on an unchanged grid keeps the nodal state: theta^n = last theta^{n+1} + P2G of what
  // other effects did to theta_p since our G2P (re-projecting through P2G(G2P(.)) each step would
  // smooth the state and cost the second-order integrators their order).
  std::vector<double> nodalState, particleLast;
  bool stateValid = false;
  bool haveHistory = false;
  double lastDt = 0;
  HeatHistory restored;  // from a checkpoint, until the first step has (re)built the geometry
  bool pendingRestore = false;

  Impl(MPI_Comm c, const HeatSetup& s, Particles<D>& p, FieldId t, std::optional<FieldId> f)
      : comm(c), setup(s), P(p), T(t), F(f), solver(c, static_cast<int>(s.heat.kernel)) {
    CALDERA_MPI(MPI_Comm_rank(comm, &rank));
    CALDERA_MPI(MPI_Comm_size(comm, &ranks));
    order = static_cast<int>(setup.heat.kernel);
    gridWidth = static_cast<int>(setup.gridKernel) + 1;
    if (order > static_cast<int>(setup.gridKernel))
      throw InputError("heat.kernel must not be wider than kernel: the grid is activated for kernel's stencil");
    const auto& h = setup.heat;
    integrator = h.integrator;
    for (const auto& m : setup.materials) {
      coefficients.emplace_back(m);
      kappaVaries |= coefficients.back().conductivityVaries();
      cVaries |= coefficients.back().specificHeatVaries();
    }
    // BDF2's history term M (theta^n - theta^{n-1}) does not conserve sum m e(theta) when M changes
    // with c(theta) each step; the scene rejects the pair (exit 2), this is the library's guard.
    if (cVaries && integrator == HeatIntegrator::BDF2)
      throw InputError("heat.integrator bdf2 does not support a specific_heat table; use backward_euler or crank_nicolson");
    // pic: 0; flip: 1; blend: flip_blend; affine: flip_blend (1, the default: affine FLIP; 0: APIC)
    flipWeight = h.transfer == HeatTransfer::Pic ? 0 : h.transfer == HeatTransfer::Flip ? 1 : h.flip_blend;
    // The affine transfer's particle gradient exists only when it is used (effects cost nothing).
    // Step 0 estimates it (estimateAffineGradients); a restarted run finds it in the checkpoint.
    if (h.transfer == HeatTransfer::Affine) gradT = P.add("temperature_gradient", D, FieldKind::Real, "K/m");
    mode = h.operator_type;
    matrixFree = mode == HeatOperator::MatrixFree;
    // BDF2 needs theta_p^{n-1}; as a particle field it migrates and is checkpointed with the rest.
    if (integrator == HeatIntegrator::BDF2) Tprev = P.add("temperature_previous", 1, FieldKind::Real, "K");
  }

  int material(std::size_t p) const { return static_cast<int>(P.integers(P.material)[p]); }

  // ---------------------------------------------------------------------------------------------
  // Geometry: thermal mass, node states, numbering, operator.
  template <class K>
  void geometry(const BlockGrid<D>& g) {
    geo.template build<K>(comm, setup, coefficients, P, T, F, gridWidth, g);
    const double t = wallSeconds();
    if (matrixFree) solver.buildShell(geo, P);
    else solver.template assemble<K>(geo, P);
    operatorSeconds += wallSeconds() - t;
  }

  HeatParticles<D> particleView() const { return geo.particles(P.template as<Vec<D>>(P.x)); }

  // ---------------------------------------------------------------------------------------------
  template <class K>
  HeatStepReport step(const BlockGrid<D>& g, double dt, long stepNo, bool moved) {
    HeatStepReport rep;
    double t0 = wallSeconds();
    int local = moved || !geo.builtFor(g, P.size());
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &local, 1, MPI_INT, MPI_MAX, comm));  // every rank alike
    const bool rebuild = local != 0;
    // Tables: the coefficients follow theta_p, so an unmoved grid rebuilds the operator on the same
    // nodes and numbering; the nodal state (FLIP, BDF2's increment) stays valid.
    const bool build = rebuild || kappaVaries || cVaries;
    if (build && mode == HeatOperator::Auto) matrixFree = chooser.next() == OperatorChoice::MatrixFree;
    operatorSeconds = 0;
    if (build) geometry<K>(g);
    rep.reassembled = build;
    if (rebuild) incrementValid = stateValid = false;
    if (pendingRestore && !moved && restored.nodal) takeRestoredNodes(P.data(T));
    pendingRestore = false;
    restored = HeatHistory{};  // its global node table is no longer needed
    const bool persistent = stateValid && flipWeight == 1;

    const HeatIntegratorStep in = HeatIntegratorStep::of(integrator, dt, lastDt, haveHistory);
    const bool bdf2 = in.bdf2;

    // P2G of the energy: theta_i^n = sum m c N theta_p / M_i. BDF2's theta_i^{n-1} is theta_i^n
    // minus the last nodal increment while the grid is unchanged; after a rebuild it is the P2G of
    // theta_p^{n-1}, which P2G(G2P(.)) has smoothed once more (an O(dx^2) bias, see docs/heat.md).
    const bool historyFromParticles = bdf2 && !incrementValid;
    const int C = historyFromParticles ? 2 : 1;
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    double* tp = P.data(T);
    const double* tprev = P.dataIf(Tprev);
    const int* block = geo.hblock.data();
    if (gradT && stepNo == 0)
      estimateAffineGradients<D, K>(g, particleView(), geo.M, geo.state, tp, P.template as<Vec<D>>(*gradT), work);
    const Vec<D>* gp = P.template asIf<Vec<D>>(gradT);
    const std::array<double, 2> bounds = temperatureBounds(comm, setup.heat, setup.walls, geo.np, geo.mc.data(), tp);
    heatKernels<D, K>().energyToGrid(g, particleView(), tp, persistent ? particleLast.data() : nullptr, gp,
                       historyFromParticles ? tprev : nullptr, work);
    theta.assign(geo.L, 0.0);
    std::vector<double> thetaPrev(bdf2 ? geo.O : 0);
    for (std::size_t i = 0; i < geo.O; ++i)
      if (geo.M[i] > 0) {
        theta[i] = work[i * C] / geo.M[i] + (persistent ? nodalState[i] : 0.0);
        if (historyFromParticles) thetaPrev[i] = work[i * C + 1] / geo.M[i];
        else if (bdf2) thetaPrev[i] = theta[i] - increment[i];
      }
    if (gp && !persistent && flipWeight > 0) projectOnGrid<D, K>(g, particleView(), tp, geo.M, theta, work, work2);

    // Right-hand side on free owned nodes (heat_integrator.hpp); Crank-Nicolson needs H_FF theta^n.
    std::vector<double> half;
    if (in.cn) {
      work2.assign(geo.L, 0.0);
      for (std::size_t i = 0; i < geo.O; ++i)
        if (geo.state[i] == kFree) work2[i] = theta[i];
      g.copyOwnersToGhosts(work2.data(), 1);
      half.resize(geo.L);
      geo.template applyH<K>(xp, work2.data(), half.data());
    }
    rep.unknowns = static_cast<int>(geo.nGlobal);
    if (geo.nGlobal > 0) {
      const double tc = wallSeconds();
      solver.setCoefficients(in.coefM, in.coefH, dt);
      operatorSeconds += wallSeconds() - tc;
      PetscScalar *bv, *xv;
      CALDERA_PETSC(VecGetArray(solver.b, &bv));
      CALDERA_PETSC(VecGetArray(solver.x, &xv));
      for (PetscInt k = 0; k < geo.nLocal; ++k) {
        const PetscInt i = geo.freeOwned[k];
        in.node(geo.M[i], dt, geo.source[i], geo.lift[i], theta[i], bdf2 ? thetaPrev[i] : 0.0, in.cn ? half[i] : 0.0,
                bv[k], xv[k]);
      }
      CALDERA_PETSC(VecRestoreArray(solver.b, &bv));
      CALDERA_PETSC(VecRestoreArray(solver.x, &xv));
      rep.assemble_seconds = wallSeconds() - t0;
      solver.solve(stepNo, rep);
      ++solvesWith[matrixFree ? 1 : 0];
      const PetscScalar* sol;
      CALDERA_PETSC(VecGetArrayRead(solver.x, &sol));
      thetaNew.assign(geo.L, 0.0);
      for (PetscInt k = 0; k < geo.nLocal; ++k) thetaNew[geo.freeOwned[k]] = sol[k];
      CALDERA_PETSC(VecRestoreArrayRead(solver.x, &sol));
    } else {
      thetaNew.assign(geo.L, 0.0);
      rep.assemble_seconds = wallSeconds() - t0;
    }
    for (std::size_t i = 0; i < geo.O; ++i)
      if (geo.state[i] == kPrescribed) thetaNew[i] = geo.prescribed[i];
    increment.resize(geo.O);
    for (std::size_t i = 0; i < geo.O; ++i) increment[i] = thetaNew[i] - theta[i];
    incrementValid = true;
    // theta^n and theta^{n+1} to the ghosts in one exchange.
    work.assign(geo.L * 2, 0.0);
    for (std::size_t i = 0; i < geo.O; ++i) {
      work[2 * i] = theta[i];
      work[2 * i + 1] = thetaNew[i];
    }
    g.copyOwnersToGhosts(work.data(), 2);

    const std::vector<double> start = cVaries ? std::vector<double>(tp, tp + geo.np) : std::vector<double>();
    heatKernels<D, K>().temperatureToParticles(g, particleView(), geo.state, work.data(), flipWeight, tp,
                                 P.dataIf(Tprev), P.template asIf<Vec<D>>(gradT));
    rep.clipped = cVaries ? limitEnthalpies<K>(g, start, bounds, tp)
                          : limitTemperatures<D, K>(comm, g, xp, block, geo.np, geo.mc.data(), geo.fixedT.data(), bounds[0],
                                                    bounds[1], tp, work).clipped;
    if (build && mode == HeatOperator::Auto && geo.nGlobal > 0) measureOperator(rep);
    rep.matrix_free = matrixFree;
    particleLast.assign(tp, tp + geo.np);
    nodalState.assign(thetaNew.begin(), thetaNew.begin() + geo.O);
    stateValid = true;
    haveHistory = true;
    lastDt = dt;
    return rep;
  }

  // c(theta): G2P gave particle p the energy mc_p (theta_p - theta_p^n), with mc_p = m_p c(theta_p^n)
  // as in M, so that sum_p of it is sum_i M_i dtheta_i. Adding it to the enthalpy instead of
  // taking theta_p as it is makes sum m e(theta) exact. The bounds hold for the enthalpy
  // (e_p(lo) .. e_p(hi), per material), and the limiter moves energy m de between particles.
  // Returns the number of particles clipped.
  template <class K>
  long limitEnthalpies(const BlockGrid<D>& g, const std::vector<double>& start, const std::array<double, 2>& bounds,
                       double* tp) {
    const double* m = P.data(P.mass);
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    std::vector<double> e(geo.np), lo(geo.np), hi(geo.np);
    for (std::size_t p = 0; p < geo.np; ++p) {
      const HeatCoefficients& k = coefficients.at(material(p));
      e[p] = k.enthalpy(start[p]) + k.specificHeat(start[p]) * (tp[p] - start[p]);
      lo[p] = k.enthalpy(bounds[0]);
      hi[p] = k.enthalpy(bounds[1]);
    }
    const LimiterBounds b{bounds[0], bounds[1], lo.data(), hi.data()};
    const LimiterReport lim = limitTemperatures<D, K>(comm, g, xp, geo.hblock.data(), geo.np, m, geo.fixedT.data(), b, e.data(), work);
    for (std::size_t p = 0; p < geo.np; ++p)
      if (std::isnan(geo.fixedT[p])) tp[p] = coefficients.at(material(p)).temperature(e[p]);
    return lim.clipped;
  }

  // The solve's cost split as the choice predicts it: paid once per build (operator, values, PC
  // set-up) and per iteration. Maxed over ranks, so that every rank makes the same next choice.
  void measureOperator(const HeatStepReport& r) {
    double c[2] = {operatorSeconds + r.setup_seconds, r.solve_seconds / std::max(r.iterations, 1)};
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, c, 2, MPI_DOUBLE, MPI_MAX, comm));
    chooser.record(matrixFree ? OperatorChoice::MatrixFree : OperatorChoice::Assembled, c[0], c[1], r.iterations);
  }

  // theta^n of the next step on an unchanged grid: the nodal state plus the P2G of what other
  // effects did to theta_p since our G2P, summed exactly as step() sums it.
  template <class K>
  std::vector<double> nextNodalState() const {
    std::vector<double> n(geo.L, 0.0);
    const Vec<D>* xp = P.template as<Vec<D>>(P.x);
    const double* tp = P.data(T);
    Stencil<D, K> st;
    for (std::size_t p = 0; p < geo.np; ++p) {
      st.compute(*geo.grid, xp[p], geo.hblock[p]);  // the heat stencil's block, as step() sums it
      for (int s = 0; s < st.size; ++s) n[st.node[s]] += st.weight[s] * geo.mc[p] * (tp[p] - particleLast[p]);
    }
    geo.grid->sumGhostsToOwners(n.data(), 1);
    for (std::size_t i = 0; i < geo.O; ++i) n[i] = geo.M[i] > 0 ? n[i] / geo.M[i] + nodalState[i] : 0.0;
    return n;
  }

  // The restored nodal state on this rank's owned nodes; particleLast = theta_p, so the next P2G
  // of the difference is exactly zero and theta^n is the stored value.
  void takeRestoredNodes(const double* tp) {
    nodalState.assign(geo.O, 0.0);
    increment.assign(geo.O, 0.0);
    for (std::size_t i = 0; i < geo.O; ++i) {
      const auto it = std::lower_bound(restored.node.begin(), restored.node.end(), geo.globalNode(i));
      if (it == restored.node.end() || *it != geo.globalNode(i)) {
        if (geo.M[i] > 0) throw InputError("heat restart: node " + std::to_string(geo.globalNode(i)) +
                                       " has thermal mass but no stored state");
        continue;
      }
      const std::size_t k = static_cast<std::size_t>(it - restored.node.begin());
      nodalState[i] = restored.theta[k];
      increment[i] = restored.increment[k];
    }
    particleLast.assign(tp, tp + geo.np);
    stateValid = incrementValid = true;
  }

};

template <int D>
HeatConduction<D>::HeatConduction(MPI_Comm comm, const HeatSetup& setup, Particles<D>& particles, FieldId temperature,
                                  std::optional<FieldId> deformation)
    : impl_(std::make_unique<Impl>(comm, setup, particles, temperature, deformation)) {}

template <int D>
HeatConduction<D>::~HeatConduction() = default;

template <int D>
HeatStepReport HeatConduction<D>::advance(const BlockGrid<D>& grid, double dt, long step, bool moved) {
  if (!(dt > 0)) throw NumericalError("heat: time step must be positive, got " + std::to_string(dt));
  return withKernel(impl_->order, [&](auto k) { return impl_->template step<decltype(k)>(grid, dt, step, moved); });
}

template <int D>
double HeatConduction<D>::thermalEnergy() const {
  const auto& P = impl_->P;
  const double* m = P.data(P.mass);
  const double* t = P.data(impl_->T);
  double e = 0;  // sum m_p e(theta_p), e = c theta for a constant c
  for (std::size_t p = 0; p < P.size(); ++p) e += m[p] * impl_->coefficients.at(impl_->material(p)).enthalpy(t[p]);
  CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, impl_->comm));
  return e;
}

template <int D>
HeatHistory HeatConduction<D>::history(bool moved) const {
  const Impl& m = *impl_;
  HeatHistory h;
  h.last_dt = m.lastDt;
  h.have_history = m.haveHistory;
  h.operator_choice = m.chooser;
  // After particles moved (a mechanics step since the last solve re-activated the grid and sorted
  // them) the nodal state belongs to a geometry that is gone, and the next advance() rebuilds anyway.
  int nodal = !moved && m.geo.built && m.geo.builtFor(*m.geo.grid, m.P.size()) && (m.stateValid || m.incrementValid) ? 1 : 0;
  CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &nodal, 1, MPI_INT, MPI_MIN, m.comm));
  h.nodal = nodal != 0;
  if (!h.nodal) return h;
  std::vector<double> theta(m.geo.O, 0.0);
  if (m.stateValid) theta = withKernel(m.order, [&](auto k) { return m.template nextNodalState<decltype(k)>(); });
  // (node, theta, increment) of the owned nodes with thermal mass, gathered on rank 0 and sorted.
  std::vector<double> mine;
  for (std::size_t i = 0; i < m.geo.O; ++i)
    if (m.geo.M[i] > 0) {
      mine.push_back(static_cast<double>(m.geo.globalNode(i)));
      mine.push_back(theta[i]);
      mine.push_back(m.incrementValid ? m.increment[i] : 0.0);
    }
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(m.ranks), offsets(m.ranks, 0);
  CALDERA_MPI(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, m.comm));
  for (int r = 1; r < m.ranks; ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  std::vector<double> all(m.rank == 0 ? offsets.back() + counts.back() : 0);
  CALDERA_MPI(MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                          m.comm));
  std::vector<std::size_t> order(all.size() / 3);
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all[3 * a] < all[3 * b]; });
  for (std::size_t k : order) {
    h.node.push_back(static_cast<std::int64_t>(all[3 * k]));
    h.theta.push_back(all[3 * k + 1]);
    h.increment.push_back(all[3 * k + 2]);
  }
  return h;
}

template <int D>
void HeatConduction<D>::restoreHistory(const HeatHistory& h) {
  Impl& m = *impl_;
  m.lastDt = h.last_dt;
  m.haveHistory = h.have_history;
  m.chooser = h.operator_choice;
  m.restored = h;
  m.pendingRestore = true;
}

template <int D>
::Mat HeatConduction<D>::operatorMatrix(const BlockGrid<D>& grid, double coefM, double coefH, double dt) {
  withKernel(impl_->order, [&](auto k) { impl_->template geometry<decltype(k)>(grid); });
  if (impl_->geo.nGlobal > 0) impl_->solver.setCoefficients(coefM, coefH, dt);
  return impl_->solver.A;
}

template <int D>
std::vector<typename HeatConduction<D>::Unknown> HeatConduction<D>::unknowns() const {
  std::vector<Unknown> u;
  for (PetscInt k = 0; k < impl_->geo.nLocal; ++k) {
    const PetscInt i = impl_->geo.freeOwned[k];
    u.push_back({impl_->geo.first + k, impl_->geo.grid->nodeCoords(i), impl_->geo.M[i]});
  }
  return u;
}

template <int D>
std::string HeatConduction<D>::operatorSummary() const {
  const Impl& m = *impl_;
  std::ostringstream os;
  os << std::setprecision(3);
  if (m.mode == HeatOperator::Assembled) os << "assembled (heat.operator)";
  else if (m.mode == HeatOperator::MatrixFree) os << "matrix_free (heat.operator)";
  else {
    const OperatorChoice& c = m.chooser;
    os << "auto: per solve from running measurements";
    if (c.cost[OperatorChoice::MatrixFree].measuredAt < 0) os << " (fewer than two operator builds: nothing measured against)";
    else
      os << " (last measured: assembled " << 1e3 * c.cost[0].fixed << " ms + " << 1e3 * c.cost[0].perIteration
         << " ms per iteration, matrix_free " << 1e3 * c.cost[1].fixed << " ms + " << 1e3 * c.cost[1].perIteration
         << " ms per iteration; last solve " << c.lastIterations << " iterations)";
  }
  os << "; solves: " << m.solvesWith[0] << " assembled, " << m.solvesWith[1] << " matrix_free";
  return os.str();
}

template <int D>
KSP HeatConduction<D>::solver() const {
  return impl_->solver.ksp;
}

template class HeatConduction<2>;
template class HeatConduction<3>;

}  // namespace caldera
