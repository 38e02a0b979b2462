// Set-up helpers for the heat tests and the heat benchmark: particles on a regular lattice, then
// the steps the Simulation takes before a heat step (space-filling-curve partition of the
// particles' base blocks, migration to the owners, the canonical particle order, grid activation).
#pragma once
#include "grid/block_grid.hpp"
#include "grid/particle_order.hpp"
#include "heat/heat_conduction.hpp"
#include "scene/scene.hpp"
#include "parallel/migration.hpp"
#include "parallel/partition.hpp"
#include "particles/particles.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>

namespace caldera::heat_testing {

// A heat-only scene on [lower, upper] with one material per entry of `materials` (density,
// specific heat, conductivity).
inline Scene scene(int D, const Vector& lower, const Vector& upper, double dx, int kernelOrder,
                   const std::vector<std::array<double, 3>>& materials) {
  Scene s;
  s.dimension = D;
  s.lower = lower;
  s.upper = upper;
  s.dx = dx;
  s.block_size = 4;
  s.kernel = static_cast<KernelOrder>(kernelOrder);
  s.heat.kernel = s.kernel;  // the tests choose the heat kernel with the grid's
  s.heat.transfer = HeatTransfer::Flip;
  s.effects = {Effect::Heat};
  s.boundary_cells = 1;
  for (std::size_t m = 0; m < materials.size(); ++m) {
    MaterialSpec mat;
    mat.name = "m" + std::to_string(m);
    mat.model = Model::FixedCorotated;
    mat.density = materials[m][0];
    mat.specific_heat = materials[m][1];
    mat.conductivity = materials[m][2];
    s.materials.push_back(mat);
  }
  return s;
}

template <int D>
Vec<D> vec(const Vector& v) {
  Vec<D> r;
  for (int a = 0; a < D; ++a) r[a] = v[a];
  return r;
}

// A body: particles on a lattice of `perAxis` points per cell per axis filling the box of cells
// [lo, hi) (positions), material from `material(x)`, temperature from `theta(x)`. Rank r keeps
// the points whose global index is r mod ranks (then distribute() moves them to their owners).
template <int D>
struct Body {
  Particles<D> P;
  FieldId T;
  long count = 0;  // global points placed so far (the next id)
  Body() { T = P.add("temperature", 1, FieldKind::Real, "K"); }
};

template <int D>
void addBox(MPI_Comm comm, Body<D>& body, const Scene& s, const Vec<D>& lo, const Vec<D>& hi, int perAxis,
            const std::function<int(const Vec<D>&)>& material, const std::function<double(const Vec<D>&)>& theta) {
  int rank, ranks;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  const double h = s.dx / perAxis;
  IVec<D> n;
  long total = 1;
  for (int a = 0; a < D; ++a) {
    n[a] = static_cast<int>(std::llround((hi[a] - lo[a]) / h));
    total *= n[a];
  }
  const double V0 = std::pow(h, D);
  auto& P = body.P;
  std::size_t k = P.size();
  P.resize(k + static_cast<std::size_t>(total / ranks + 1));
  for (long g = 0; g < total; ++g) {
    if (g % ranks != rank) continue;
    Vec<D> x;
    long r = g;
    for (int a = 0; a < D; ++a) {
      x[a] = lo[a] + (r % n[a] + 0.5) * h;
      r /= n[a];
    }
    const int m = material(x);
    P.integers(P.id)[k] = static_cast<std::int64_t>(body.count + g);
    P.integers(P.material)[k] = m;
    P.data(P.mass)[k] = s.materials[m].density * V0;
    P.data(P.volume0)[k] = V0;
    P.template as<Vec<D>>(P.x)[k] = x;
    P.data(body.T)[k] = theta(x);
    ++k;
  }
  P.resize(k);
  body.count += total;
}

// Adds one particle (every rank calls it; rank 0 keeps it).
template <int D>
void addParticle(MPI_Comm comm, Body<D>& body, const Scene& s, const Vec<D>& x, double volume, int m,
                 double theta, double massScale = 1.0) {
  int rank;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) {
    auto& P = body.P;
    const std::size_t k = P.size();
    P.resize(k + 1);
    P.integers(P.id)[k] = static_cast<std::int64_t>(body.count);
    P.integers(P.material)[k] = m;
    P.data(P.mass)[k] = s.materials[m].density * volume * massScale;
    P.data(P.volume0)[k] = volume;
    P.template as<Vec<D>>(P.x)[k] = x;
    P.data(body.T)[k] = theta;
  }
  body.count += 1;
}

// What the Simulation does before a heat step: partition, migrate, activate.
template <int D>
struct World {
  Partition partition;
  std::unique_ptr<BlockGrid<D>> grid;
};

template <int D>
World<D> distribute(MPI_Comm comm, const Scene& s, Particles<D>& P) {
  const BlockLattice<D> lattice(vec<D>(s.lower), vec<D>(s.upper), s.dx, s.block_size);
  World<D> w;
  w.grid = std::make_unique<BlockGrid<D>>(comm, lattice);
  const int width = static_cast<int>(s.kernel) + 1;
  const Vec<D>* x = P.template as<Vec<D>>(P.x);
  std::map<BlockKey, double> weights;
  for (std::size_t p = 0; p < P.size(); ++p) weights[w.grid->blockOf(w.grid->baseNode(x[p], width))] += 1;
  std::vector<std::pair<BlockKey, double>> local(weights.begin(), weights.end());
  w.partition = Partition::spaceFillingCurve(comm, local);
  std::vector<int> dest(P.size());
  for (std::size_t p = 0; p < P.size(); ++p)
    dest[p] = w.partition.owner(w.grid->blockOf(w.grid->baseNode(x[p], width)));
  migrate(comm, P, dest);
  sortCanonically(*w.grid, P, width);  // as the Simulation orders them before activating
  w.grid->activate(P.template as<Vec<D>>(P.x), P.size(), width, w.partition);
  return w;
}

// (id, temperature) of every particle, gathered on rank 0 and sorted by id.
template <int D>
std::vector<std::pair<long, double>> gatherTemperatures(MPI_Comm comm, const Body<D>& body) {
  int rank, ranks;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  std::vector<double> mine;
  for (std::size_t p = 0; p < body.P.size(); ++p) {
    mine.push_back(static_cast<double>(body.P.integers(body.P.id)[p]));
    mine.push_back(body.P.data(body.T)[p]);
  }
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(ranks), offsets(ranks, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  for (int r = 1; r < ranks; ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  std::vector<double> all(rank == 0 ? offsets.back() + counts.back() : 0);
  MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, comm);
  std::vector<std::pair<long, double>> out;
  for (std::size_t k = 0; k + 1 < all.size(); k += 2) out.push_back({std::lround(all[k]), all[k + 1]});
  std::sort(out.begin(), out.end());
  return out;
}

// A heat-only run: scene, particles, grid and solver, built in place (the solver keeps a reference
// to the particles, so a Run never moves).
template <int D>
struct HeatRun {
  MPI_Comm comm;
  Scene s;
  Body<D> body;
  World<D> w;
  std::unique_ptr<HeatConduction<D>> heat;
  HeatRun(MPI_Comm c, Scene sc) : comm(c), s(std::move(sc)) {}
  HeatRun(const HeatRun&) = delete;
  HeatRun& operator=(const HeatRun&) = delete;
  void start() {
    w = distribute(comm, s, body.P);
    heat = std::make_unique<HeatConduction<D>>(comm, HeatSetup::of(s), body.P, body.T);
  }
  HeatStepReport step(double dt, long n, bool moved = false) { return heat->advance(*w.grid, dt, n, moved); }
  double energy() const { return heat->thermalEnergy(); }
  double* theta() { return body.P.data(body.T); }
  std::size_t size() const { return body.P.size(); }
  const Vec<D>* x() const { return body.P.template as<Vec<D>>(body.P.x); }
  // Global min and max of the particle temperatures, and whether all are finite.
  std::array<double, 2> range() const {
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (std::size_t p = 0; p < size(); ++p) {
      const double t = body.P.data(body.T)[p];
      if (!std::isfinite(t)) { lo = -std::numeric_limits<double>::infinity(); hi = -lo; break; }
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_DOUBLE, MPI_MIN, comm);
    MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_DOUBLE, MPI_MAX, comm);
    return {lo, hi};
  }
  // sum_p m c (theta_p - f(x_p))^2 / sum_p m c f(x_p)^2, square-rooted: relative L2 error.
  double error(const std::function<double(const Vec<D>&)>& f) const {
    double e[2] = {0, 0};
    for (std::size_t p = 0; p < size(); ++p) {
      const double w = body.P.data(body.P.mass)[p] * s.materials[int(body.P.integers(body.P.material)[p])].specific_heat;
      const double fx = f(x()[p]);
      e[0] += w * std::pow(body.P.data(body.T)[p] - fx, 2);
      e[1] += w * fx * fx;
    }
    MPI_Allreduce(MPI_IN_PLACE, e, 2, MPI_DOUBLE, MPI_SUM, comm);
    return std::sqrt(e[0] / e[1]);
  }
};

}  // namespace caldera::heat_testing
