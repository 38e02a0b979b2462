// Stability suite: whole simulations of hard cases, run on 1 and 2 ranks (label `stability`).
// Every case asserts, at regular checkpoints and at the end of the run:
//   - no NaN or Inf in any particle field (every field the scene allocates, on every rank);
//   - no particle outside the domain, and particlesEscaped() summed over ranks == 0 (no particle
//     got so far past a wall plane that its stencil left the grid);
//   - after every step, no particle inside a wall layer: every particle is on the fluid side of the
//     wall planes, max(boundaries.cells - 1, 1) cells in from each face (docs/scene.md, boundaries);
//   - no NumericalError (a non-finite velocity / wave speed, a heat KSP solve that failed);
//   - what the case is about (each TEST states it): where the body went, how far it spread or
//     settled, measured on its bounding box and centre of mass at the start and at the end;
//   - energy: in dissipative scenes the total energy E = kinetic + potential + elastic (+ thermal)
//     never exceeds E_0 (1 + rel) + abs, with rel and abs stated per case. Potential energy is
//     -m g.x with the floor at y = 0, so E_0 is the energy the scene can release.
// The scenes are YAML text (they go through the real parser), with output off.
#include "core/error.hpp"
#include "scene/scene.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <mpi.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace caldera {
namespace {

MPI_Comm world() { return PETSC_COMM_WORLD; }

long globalSum(long v) {
  long out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_LONG, MPI_SUM, world());
  return out;
}
double globalMax(double v) {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, world());
  return out;
}
double globalMin(double v) {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MIN, world());
  return out;
}

// Per-case limits.
struct Limits {
  double energyRel = 1e-3;   // E(t) <= E_0 (1 + energyRel) + energyAbs
  double energyAbs = 0;      // J (per unit depth in 2D)
  bool checkEnergy = true;
  int every = 10;            // steps between checks (the last step is always checked)
};

struct Outcome {
  long steps = 0;
  bool ok = true;  // false: a check failed or the run threw (the test already failed)
  Totals first, last;
  double maxEnergy = -HUGE_VAL, minY = HUGE_VAL;
  // Bounding box and centre of mass of all particles, at the start (first*) and at the last check.
  std::vector<double> firstLo, firstHi, firstCentre, lo, hi, centre;
  double width(int a = 0) const { return hi[a] - lo[a]; }
  double firstWidth(int a = 0) const { return firstHi[a] - firstLo[a]; }
  double height() const { return hi[1] - lo[1]; }
  double firstHeight() const { return firstHi[1] - firstLo[1]; }
};

// The mass-weighted centre of all particles.
template <int D>
std::vector<double> centreOfMass(const Simulation<D>& sim) {
  const auto& P = sim.particles();
  const Vec<D>* x = P.template as<Vec<D>>(P.x);
  const double* m = P.data(P.mass);
  std::vector<double> sums(D + 1, 0.0), all(D + 1);
  for (std::size_t p = 0; p < P.size(); ++p) {
    for (int a = 0; a < D; ++a) sums[a] += m[p] * x[p][a];
    sums[D] += m[p];
  }
  MPI_Allreduce(sums.data(), all.data(), D + 1, MPI_DOUBLE, MPI_SUM, world());
  std::vector<double> c(D);
  for (int a = 0; a < D; ++a) c[a] = all[a] / all[D];
  return c;
}

template <int D>
long nonFiniteValues(const Simulation<D>& sim, std::string* which) {
  long bad = 0;
  for (const auto& f : sim.particles().fields()) {
    long here = 0;
    for (double v : f.values)
      if (!std::isfinite(v)) ++here;
    if (here && which) *which += f.name + " ";
    bad += here;
  }
  return globalSum(bad);
}

// Particles outside [lower, upper] on any axis (global count); the global bounding box of the
// particles goes to lo/hi.
template <int D>
long outsideDomain(const Simulation<D>& sim, Vec<D>& lo, Vec<D>& hi) {
  const auto& P = sim.particles();
  const Vec<D>* x = P.template as<Vec<D>>(P.x);
  const Scene& s = sim.scene();
  long out = 0;
  lo.setConstant(HUGE_VAL);
  hi.setConstant(-HUGE_VAL);
  for (std::size_t p = 0; p < P.size(); ++p) {
    for (int a = 0; a < D; ++a)
      if (!(x[p][a] >= s.lower[a] && x[p][a] <= s.upper[a])) {
        ++out;
        break;
      }
    lo = lo.cwiseMin(x[p]);
    hi = hi.cwiseMax(x[p]);
  }
  for (int a = 0; a < D; ++a) {
    lo[a] = globalMin(lo[a]);
    hi[a] = globalMax(hi[a]);
  }
  return globalSum(out);
}

std::string str(const std::vector<double>& v) {
  std::ostringstream os;
  os.precision(4);
  os << "(";
  for (std::size_t a = 0; a < v.size(); ++a) os << (a ? ", " : "") << v[a];
  os << ")";
  return os.str();
}

template <int D> std::string str(const Vec<D>& v) {
  std::ostringstream os;
  os << "(";
  for (int a = 0; a < D; ++a) os << (a ? ", " : "") << v[a];
  os << ")";
  return os.str();
}

// Particles inside a wall layer (global count): beyond a wall plane, max(cells - 1, 1) cells in from
// a domain face.
template <int D>
long insideWallLayers(const Simulation<D>& sim) {
  const auto& P = sim.particles();
  const Vec<D>* x = P.template as<Vec<D>>(P.x);
  const Scene& s = sim.scene();
  const double depth = std::max(s.boundary_cells - 1, 1) * s.dx;
  long in = 0;
  for (std::size_t p = 0; p < P.size(); ++p)
    for (int a = 0; a < D; ++a)
      if (x[p][a] < s.lower[a] + depth || x[p][a] > s.upper[a] - depth) {
        ++in;
        break;
      }
  return globalSum(in);
}

// The checks of one moment of the run; false when one failed (identically on every rank).
template <int D>
bool checkNow(const Simulation<D>& sim, const Limits& lim, Outcome& o, const char* name) {
  std::string which;
  const long bad = nonFiniteValues(sim, &which);
  EXPECT_EQ(bad, 0) << name << ": non-finite particle values at step " << sim.steps() << " (t = " << sim.time()
                    << ") in fields: " << which;
  Vec<D> lo, hi;
  const long out = outsideDomain(sim, lo, hi);
  o.minY = std::min(o.minY, lo[1]);
  o.lo.assign(lo.data(), lo.data() + D);
  o.hi.assign(hi.data(), hi.data() + D);
  o.centre = centreOfMass(sim);
  if (o.firstLo.empty()) o.firstLo = o.lo, o.firstHi = o.hi, o.firstCentre = o.centre;
  EXPECT_EQ(out, 0) << name << ": particles outside the domain at step " << sim.steps();
  const long escaped = globalSum(static_cast<long>(sim.particlesEscaped()));
  EXPECT_EQ(escaped, 0) << name << ": particles got past a wall plane out of the grid by step "
                        << sim.steps() << " (t = " << sim.time() << "); particle bounding box " << str<D>(lo) << " - "
                        << str<D>(hi) << ", domain dx " << sim.scene().dx;
  const Totals t = sim.totals();
  const double E = t.total_energy();
  o.maxEnergy = std::max(o.maxEnergy, E);
  bool energyOk = true;
  if (lim.checkEnergy) {
    const double E0 = o.first.total_energy();
    const double bound = E0 * (1 + lim.energyRel) + lim.energyAbs;
    energyOk = std::isfinite(E) && E <= bound;
    EXPECT_TRUE(energyOk) << name << ": total energy grew at step " << sim.steps() << " (t = " << sim.time()
                          << "): E = " << E << " > bound " << bound << " (E_0 = " << E0 << ", kinetic " << t.kinetic
                          << ", potential " << t.potential << ", elastic " << t.elastic << ", thermal " << t.thermal
                          << ")";
  }
  EXPECT_EQ(t.particles, o.first.particles) << name << ": particle count changed";
  o.last = t;
  return bad == 0 && out == 0 && escaped == 0 && energyOk;
}

// Steps the simulation `steps` times with the stable dt (or `fixedDt` when > 0), checking every
// lim.every steps. A NumericalError fails the test with its message.
template <int D>
Outcome runCase(Simulation<D>& sim, long steps, const Limits& lim, const char* name, double fixedDt = 0,
                const std::function<void(Simulation<D>&)>& afterStep = {}, double endTime = 0) {
  Outcome o;
  o.first = sim.totals();
  o.last = o.first;
  try {
    if (!checkNow(sim, lim, o, name)) {
      o.ok = false;
      return o;
    }
    for (long n = 1; n <= steps && (endTime <= 0 || sim.time() < endTime); ++n) {
      const double dt = fixedDt > 0 ? fixedDt : sim.stableTimeStep();
      sim.step(dt);
      o.steps = n;
      const long inLayers = insideWallLayers(sim);
      if (inLayers > 0) {
        ADD_FAILURE() << name << ": " << inLayers << " particles inside the wall layers after step " << n
                      << " (t = " << sim.time() << ")";
        o.ok = false;
        return o;
      }
      if (afterStep) afterStep(sim);
      if (n % lim.every == 0 || n == steps || (endTime > 0 && sim.time() >= endTime)) {
        if (!checkNow(sim, lim, o, name)) {
          o.ok = false;
          return o;
        }
      }
    }
  } catch (const NumericalError& e) {
    ADD_FAILURE() << name << ": NumericalError after " << o.steps << " steps: " << e.what();
    o.ok = false;
  }
  int rank = 0;
  MPI_Comm_rank(world(), &rank);
  if (rank == 0)
    std::printf("%s: %ld steps to t = %.4g s, %lld particles; E_0 %.6g, max E %.6g (%+.2e rel), E_end %.6g "
                "(kinetic %.3g, potential %.6g, elastic %.3g, thermal %.6g); min y %.4g; box %s - %s -> %s - %s, "
                "centre %s -> %s\n",
                name, o.steps, sim.time(), static_cast<long long>(o.first.particles), o.first.total_energy(),
                o.maxEnergy, o.maxEnergy / o.first.total_energy() - 1, o.last.total_energy(), o.last.kinetic,
                o.last.potential, o.last.elastic, o.last.thermal, o.minY, str(o.firstLo).c_str(),
                str(o.firstHi).c_str(), str(o.lo).c_str(), str(o.hi).c_str(), str(o.firstCentre).c_str(),
                str(o.centre).c_str());
  return o;
}

std::string sandMaterial(const std::string& model, double E, double nu, double phi, double rho = 1600) {
  std::ostringstream os;
  os.precision(17);
  os << "  - {name: sand, model: " << model << ", density: " << rho << ", youngs_modulus: " << E
     << ", poisson_ratio: " << nu << ", friction_angle_deg: " << phi << "}\n";
  return os.str();
}

std::string sandLame(double mu, double lambda, double phi, double rho = 1600) {
  std::ostringstream os;
  os.precision(17);
  os << "  - {name: sand, model: unilateral_quartic, density: " << rho << ", mu: " << mu << ", lambda: " << lambda
     << ", friction_angle_deg: " << phi << "}\n";
  return os.str();
}

// μ(I) sand (friction_law: mu_of_I) with the glass beads of Jop et al. (2006) unless told otherwise.
std::string sandMuOfI(const std::string& model, double grainDiameter = 0.53e-3, double mu2 = 0.643) {
  std::ostringstream os;
  os.precision(17);
  os << "  - {name: sand, model: " << model << ", density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3, "
     << "friction_law: mu_of_I, mu_s: 0.382, mu_2: " << mu2 << ", I_0: 0.279, grain_diameter: " << grainDiameter
     << ", grain_density: 2450}\n";
  return os.str();
}

struct SandScene {
  int dimension = 2;
  std::string domain = "{lower: [0, 0], upper: [0.6, 0.6], dx: 0.01}";
  std::string time = "{end: 10.0, cfl: 0.5, dt_max: 2.0e-4}";
  bool gravity = true;
  std::string gravityVector;
  bool plasticity = true;
  std::string materials = sandMaterial("unilateral_quartic", 1.0e6, 0.3, 30);
  std::string bodies;
  std::string boundaries = "{default: {type: separating, friction: 0.5}, y_lower: {type: sticky}}";
  Scene parse(const std::string& name) const {
    std::ostringstream os;
    os << "dimension: " << dimension << "\ndomain: " << domain << "\nkernel: quadratic\ntime: " << time
       << "\neffects: [mechanics" << (gravity ? ", gravity" : "") << (plasticity ? ", plasticity" : "") << "]\n";
    if (gravity && !gravityVector.empty()) os << "gravity: " << gravityVector << "\n";
    os << "materials:\n" << materials << "bodies:\n" << bodies << "boundaries: " << boundaries
       << "\noutput: {write: false}\n";
    return parseScene(os.str(), name);
  }
};

const char* kColumnHigh = "  - {shape: box, lower: [0.25, 0.3], upper: [0.35, 0.5], material: sand, particles_per_cell: 9}\n";
const char* kColumnOnFloor = "  - {shape: box, lower: [0.25, 0.02], upper: [0.35, 0.22], material: sand, particles_per_cell: 9}\n";

// A sand column (0.1 x 0.2 m, 1800 particles) falls 0.28 m onto a sticky floor, splashes and settles.
// Dissipative: E <= E_0 (1 + 1e-3); at the end almost at rest (kinetic < 1 % of E_0) and no lower
// than the floor's wall layer.
TEST(Stability, SandColumnDroppedOntoFloor) {
  SandScene s;
  s.bodies = kColumnHigh;
  Simulation<2> sim(world(), s.parse("sand-drop"));
  Limits lim;
  const Outcome o = runCase<2>(sim, 6000, lim, "sand column drop", 0, {}, 0.5);
  ASSERT_TRUE(o.ok);
  EXPECT_LT(o.last.kinetic, 0.01 * o.first.total_energy()) << "not settled";
  EXPECT_GT(o.minY, 0.01);
}

// The same drop with the St.Venant-Kirchhoff Hencky energy (no unilateral cut-off in tension).
TEST(Stability, SandColumnDroppedStvkHencky) {
  SandScene s;
  s.materials = sandMaterial("stvk_hencky", 1.0e6, 0.3, 30);
  s.bodies = kColumnHigh;
  Simulation<2> sim(world(), s.parse("sand-drop-stvk"));
  const Outcome o = runCase<2>(sim, 6000, Limits{}, "stvk_hencky column drop", 0, {}, 0.6);
  ASSERT_TRUE(o.ok);
  EXPECT_LT(o.last.kinetic, 0.01 * o.first.total_energy()) << "not settled";
}

// The drop with μ(I), for every energy: the splash has free surfaces (p -> 0, I -> ∞) and
// separating grains (tr h > 0, stress-free), the settled heap I -> 0. Dissipative and settled.
TEST(Stability, SandColumnDroppedMuOfI) {
  for (const char* model : {"unilateral_quartic", "stvk_hencky", "quartic"}) {
    SandScene s;
    s.materials = sandMuOfI(model);
    s.bodies = kColumnHigh;
    Simulation<2> sim(world(), s.parse(std::string("sand-drop-mu-of-I-") + model));
    const Outcome o = runCase<2>(sim, 6000, Limits{}, (std::string("mu(I) column drop, ") + model).c_str(), 0, {}, 0.5);
    ASSERT_TRUE(o.ok) << model;
    EXPECT_LT(o.last.kinetic, 0.01 * o.first.total_energy()) << model << ": not settled";
    EXPECT_GT(o.minY, 0.01) << model;
  }
}

// The drop with the volume correction (separated grains re-pack without stress), every energy with a
// constant friction and StVK–Hencky with μ(I): the landing compacts the splash. Dissipative and settled.
TEST(Stability, SandColumnDroppedVolumeCorrection) {
  const std::string on = ", volume_correction: true}";
  for (const char* model : {"unilateral_quartic", "stvk_hencky", "quartic"})
    for (bool rate : {false, true}) {
      if (rate && std::string(model) != "stvk_hencky") continue;  // μ(I) drops every energy without it
      SandScene s;
      s.materials = rate ? sandMuOfI(model) : sandMaterial(model, 1.0e6, 0.3, 30);
      s.materials.replace(s.materials.rfind('}'), 1, on);
      s.bodies = kColumnHigh;
      const std::string name = std::string("volume-corrected column drop, ") + model + (rate ? ", mu(I)" : "");
      Simulation<2> sim(world(), s.parse(name));
      double stored = 0;  // the splash separates grains: the correction has work to do
      const auto dilation = [&](Simulation<2>& run) {
        const FieldId f = run.particles().find("dilation");
        for (std::size_t p = 0; f >= 0 && p < run.particles().size(); ++p)
          stored = std::max(stored, run.particles().data(f)[p]);
      };
      const Outcome o = runCase<2>(sim, 6000, Limits{}, name.c_str(), 0, dilation, 0.5);
      ASSERT_TRUE(o.ok) << name;
      EXPECT_LT(o.last.kinetic, 0.01 * o.first.total_energy()) << name << ": not settled";
      EXPECT_GT(o.minY, 0.01) << name;
      EXPECT_GT(globalMax(stored), 1e-3) << name << ": no grain ever separated";
    }
}

// μ(I) at the ends of its range: grains of 1 m (I of order 1e3 at every flowing state: μ -> μ_2 = 1.5)
// and of 1 nm (I ~ 1e-6: μ -> μ_s), on the column under 100 g. The friction is what the grain size
// makes it: both run out to the walls, but the heap of the fine grains (μ_s = 0.38, 21°) ends far
// flatter than the one of the coarse grains (μ_2 = 1.5, 56°). Measured: heap 0.053 m vs 0.137 m
// high, centre of mass at 0.040 m vs 0.064 m.
TEST(Stability, SandMuOfIExtremeGrains) {
  std::map<double, Outcome> runs;
  for (double d : {1.0, 1e-9}) {
    SandScene s;
    s.gravityVector = "[0, -981]";
    s.materials = sandMuOfI("unilateral_quartic", d, 1.5);
    s.bodies = kColumnOnFloor;
    Simulation<2> sim(world(), s.parse("sand-mu-of-I-extreme"));
    const Outcome o = runCase(sim, 1000, Limits{}, d > 1e-3 ? "mu(I), 1 m grains" : "mu(I), 1 nm grains");
    ASSERT_TRUE(o.ok) << d;
    EXPECT_GT(o.minY, 0.01) << d;
    runs[d] = o;
  }
  EXPECT_LT(runs[1e-9].height(), 0.6 * runs[1.0].height()) << "the fine grains' heap is not flatter";
  EXPECT_LT(runs[1e-9].centre[1], runs[1.0].centre[1] - 0.01);
}

// A sand block thrown at 3 m/s (10 % of the P-wave speed) into a sticky wall, no gravity: it is
// squeezed against the wall and stopped. E = kinetic + elastic <= E_0 (1 + 1e-3).
TEST(Stability, SandThrownIntoStickyWall) {
  SandScene s;
  s.gravity = false;
  s.bodies = "  - {shape: box, lower: [0.1, 0.2], upper: [0.3, 0.4], material: sand, particles_per_cell: 9, velocity: [-3, 0]}\n";
  s.boundaries = "{default: {type: separating, friction: 0.5}, x_lower: {type: sticky}}";
  Simulation<2> sim(world(), s.parse("sand-wall"));
  const Outcome o = runCase(sim, 1000, Limits{}, "sand thrown into a sticky wall");
  ASSERT_TRUE(o.ok);
  EXPECT_LT(o.last.kinetic, 0.2 * o.first.kinetic) << "the wall did not stop it";
}

// Gravity x 100 (981 m/s^2) on a sand column standing on the floor: the hydrostatic pressure at the
// base, rho g H = 3.1e5 Pa, is a third of Young's modulus. E <= E_0 (1 + 1e-3): the elastic
// energy the compressed column stores (~1 % of E_0 at the end) is paid for by the potential energy
// it loses, so no extra allowance is needed (measured: max E = E_0).
TEST(Stability, SandUnderHundredTimesGravity) {
  SandScene s;
  s.gravityVector = "[0, -981]";
  s.bodies = kColumnOnFloor;
  Simulation<2> sim(world(), s.parse("sand-100g"));
  const Outcome o = runCase(sim, 2000, Limits{}, "sand under 100 g");
  ASSERT_TRUE(o.ok);
  EXPECT_GT(o.minY, 0.01);
  // A column twice as high as wide at 30° collapses into a heap, faster under 100 g, and rests
  // (measured: 0.057 m high and 0.55 m wide from 0.197 x 0.097 m, kinetic 6e-5 E_0).
  EXPECT_LT(o.height(), 0.5 * o.firstHeight()) << "the column did not collapse";
  EXPECT_GT(o.width(), 3 * o.firstWidth()) << "the column did not spread";
  EXPECT_LT(o.last.kinetic, 0.01 * o.first.total_energy()) << "not at rest";
}

// Friction angle 0 degrees: the column flows out like a (dissipative) fluid along a frictionless
// separating floor, pressing its bottom row down all along the run-out. Dissipative:
// E <= E_0 (1 + 1e-3), and (runCase) no particle inside a wall layer after any step.
// With the former default (a 2-row layer, nodes 0 and 1, and no wall plane) a film of the bottom
// row slid inside the layer: a particle in [dx, 1.5 dx) took ~18 % of its weight from the free
// node 2, and two particles crept down to the clamp at y = dx by step 1770.
TEST(Stability, FrictionAngleZeroDefaultWallLayer) {
  SandScene s;
  s.materials = sandMaterial("unilateral_quartic", 1.0e6, 0.3, 0);
  s.bodies = kColumnOnFloor;
  s.boundaries = "{default: {type: separating, friction: 0.0}}";
  Simulation<2> sim(world(), s.parse("sand-phi0"));
  const Outcome o = runCase(sim, 2000, Limits{}, "friction angle 0");
  ASSERT_TRUE(o.ok);
  // No friction to hold a slope: it runs out from wall to wall, symmetric about where it stood,
  // and still sloshes up the walls (measured: 0.56 m wide, centre of mass 0.12 -> 0.089 m).
  EXPECT_GT(o.width(), 4 * o.firstWidth()) << "it did not run out";
  EXPECT_LT(o.centre[1], 0.85 * o.firstCentre[1]) << "it did not slump";
  EXPECT_NEAR(o.centre[0], o.firstCentre[0], 0.01) << "the run-out is not symmetric";
}

// The same with that 2-row layer (boundaries.cells: 2, the wall plane at y = dx): the plane holds
// every particle.
TEST(Stability, FrictionAngleZeroTwoRowWalls) {
  SandScene s;
  s.materials = sandMaterial("unilateral_quartic", 1.0e6, 0.3, 0);
  s.bodies = kColumnOnFloor;
  s.boundaries = "{default: {type: separating, friction: 0.0}, cells: 2}";
  Simulation<2> sim(world(), s.parse("sand-phi0-2"));
  const Outcome o = runCase(sim, 2000, Limits{}, "friction angle 0, 2-row walls");
  ASSERT_TRUE(o.ok);
  EXPECT_GT(o.width(), 4 * o.firstWidth()) << "it did not run out";
  EXPECT_LT(o.centre[1], 0.85 * o.firstCentre[1]) << "it did not slump";
  EXPECT_NEAR(o.centre[0], o.firstCentre[0], 0.01) << "the run-out is not symmetric";
}

// Friction angle 80 degrees (alpha near its maximum), against the same column at 30°: the higher
// friction holds a steeper heap. It does not stand unchanged, as a Mohr-Coulomb column at 80°
// would: measured after 0.4 s, 0.111 m high and 0.365 m wide from 0.197 x 0.097 m, centre of mass
// 0.12 -> 0.063 m (see the report of issue 21); asserted is only that it ends higher and
// narrower than the 30° column.
TEST(Stability, FrictionAngleEighty) {
  std::map<double, Outcome> runs;
  for (double phi : {80.0, 30.0}) {
    SandScene s;
    s.materials = sandMaterial("unilateral_quartic", 1.0e6, 0.3, phi);
    s.bodies = kColumnOnFloor;
    Simulation<2> sim(world(), s.parse("sand-phi" + std::to_string(int(phi))));
    runs[phi] = runCase(sim, 2000, Limits{}, phi > 45 ? "friction angle 80" : "friction angle 30 (for 80)");
    ASSERT_TRUE(runs[phi].ok) << phi;
  }
  EXPECT_GT(runs[80].height(), runs[30].height() + 0.01) << "80° holds no steeper heap than 30°";
  EXPECT_LT(runs[80].width(), runs[30].width() - 0.02);
  EXPECT_GT(runs[80].centre[1], runs[30].centre[1] + 0.005);
  EXPECT_NEAR(runs[80].centre[0], runs[80].firstCentre[0], 0.01) << "not symmetric";
}

// Very soft sand, mu = 1e2 Pa, lambda = 2e2 Pa (rho g H / mu = 31: it cannot hold its own weight
// elastically, J falls far below 1): dt capped by dt_max. Dissipative, E <= E_0 (1 + 1e-3).
TEST(Stability, VerySoftSandMu1e2) {
  SandScene s;
  s.materials = sandLame(1.0e2, 2.0e2, 30);
  s.bodies = kColumnOnFloor;
  Simulation<2> sim(world(), s.parse("sand-soft"));
  const Outcome o = runCase(sim, 2000, Limits{}, "mu = 1e2");
  ASSERT_TRUE(o.ok);
  EXPECT_GT(o.minY, 0.01);
  // It cannot carry its weight: it slumps into a flat heap (measured: 0.061 m high from 0.197 m,
  // centre of mass 0.12 -> 0.040 m).
  EXPECT_LT(o.height(), 0.5 * o.firstHeight()) << "the soft column stood";
  EXPECT_LT(o.centre[1], o.firstCentre[1] - 0.05);
}

// Very stiff sand, mu = lambda = 1e9 Pa: the P-wave speed is 1370 m/s, so the CFL step is ~3.6e-6 s;
// 600 steps of a column hitting the floor at 1 m/s. E <= E_0 (1 + 1e-3).
TEST(Stability, VeryStiffSandMu1e9) {
  SandScene s;
  s.materials = sandLame(1.0e9, 1.0e9, 30);
  s.bodies = "  - {shape: box, lower: [0.25, 0.025], upper: [0.35, 0.225], material: sand, particles_per_cell: 9, velocity: [0.3, -1]}\n";
  Simulation<2> sim(world(), s.parse("sand-stiff"));
  // The quartic energies have no stiffness at zero strain; the CFL wave speed is floored at 0.1 of
  // the small-strain P-wave speed sqrt((lambda + 2 mu) / rho) (kWaveSpeedFloor), so the first step
  // may be up to 10x the linear CFL step; it must still be far below dt_max.
  const double cP = std::sqrt((1.0e9 + 2 * 1.0e9) / 1600), dt = sim.stableTimeStep();
  EXPECT_LE(dt, 1.0001 * 0.5 * 0.01 / (0.1 * cP)) << "the CFL step did not see the stiffness";
  double dtMin = dt;
  const Outcome o = runCase<2>(sim, 1000, Limits{}, "mu = 1e9", 0,
                               [&](Simulation<2>& s) { dtMin = std::min(dtMin, s.stableTimeStep()); });
  int rank = 0;
  MPI_Comm_rank(world(), &rank);
  if (rank == 0) std::printf("mu = 1e9: first dt %.3g s, smallest dt %.3g s, linear CFL dt %.3g s\n", dt, dtMin, 0.5 * 0.01 / cP);
  ASSERT_TRUE(o.ok);
  // The sticky floor stops the base at once, the cohesionless grains above keep coming and the
  // column is crushed (measured after 0.031 s: base at 0.025 m as at the start, 0.167 m high from
  // 0.197 m, centre of mass 2.2 cm lower where free fall would give 3.6 cm). A floor that did not
  // hold would let it fall whole, its height unchanged.
  const double t = sim.time(), fall = 1.0 * t + 0.5 * 9.81 * t * t;
  EXPECT_NEAR(o.lo[1], o.firstLo[1], 0.5 * sim.scene().dx) << "the base did not stop at the floor";
  EXPECT_LT(o.height(), o.firstHeight() - 0.01) << "the top did not come down onto the stopped base";
  EXPECT_LT(o.firstCentre[1] - o.centre[1], 0.8 * fall) << "it fell as if there were no floor";
}

// A sand body touching the wall planes: it fills the lower-left corner from the planes (two cells in
// from each face, the edge of the region particles may occupy) and is thrown into the corner at 2 m/s per
// axis. No particle may get past the walls (particlesEscaped() == 0); dissipative.
TEST(Stability, BodyTouchingBoundaryLayer) {
  SandScene s;
  s.bodies = "  - {shape: box, lower: [0.0201, 0.0201], upper: [0.2, 0.2], material: sand, particles_per_cell: 9, velocity: [-2, -2]}\n";
  s.boundaries = "{default: {type: separating, friction: 0.3}}";
  Simulation<2> sim(world(), s.parse("sand-edge"));
  const Outcome o = runCase(sim, 1000, Limits{}, "body at the domain edge");
  ASSERT_TRUE(o.ok);
  // The walls hold it where it stands: its lower-left corner stays at the planes while it splashes
  // out of the corner, and the impact takes most of its kinetic energy (measured: corner within
  // 0.15 dx, kinetic 13 % of the initial).
  const double dx = sim.scene().dx;
  EXPECT_NEAR(o.lo[0], o.firstLo[0], 0.5 * dx);
  EXPECT_NEAR(o.lo[1], o.firstLo[1], 0.5 * dx);
  EXPECT_LT(o.last.kinetic, 0.3 * o.first.kinetic) << "the walls did not stop it";
}

// 3D: a sand cube (512 particles) dropped into a corner of the box with a sideways velocity.
TEST(Stability, SandCubeIntoCorner3D) {
  SandScene s;
  s.dimension = 3;
  s.domain = "{lower: [0, 0, 0], upper: [0.2, 0.2, 0.2], dx: 0.02}";
  s.bodies = "  - {shape: box, lower: [0.04, 0.08, 0.04], upper: [0.12, 0.16, 0.12], material: sand, particles_per_cell: 8, velocity: [-1, -1, -1]}\n";
  Simulation<3> sim(world(), s.parse("sand-3d"));
  const Outcome o = runCase(sim, 1000, Limits{}, "3D sand cube into a corner");
  ASSERT_TRUE(o.ok);
  // It starts against the x and z wall planes: they hold it there while it falls onto the floor,
  // spreads along it and comes to rest (measured: corner within 0.03 dx, centre 3.6 cm lower,
  // 0.097 m wide from 0.07 m, kinetic 5e-5 of the initial).
  const double dx = sim.scene().dx;
  for (int a : {0, 2}) {
    EXPECT_NEAR(o.lo[a], o.firstLo[a], 0.5 * dx) << "axis " << a;
    EXPECT_GT(o.width(a), o.firstWidth(a) + 0.5 * dx) << "axis " << a << ": it did not spread";
  }
  EXPECT_LT(o.centre[1], o.firstCentre[1] - 0.02) << "it did not land";
  EXPECT_LT(o.last.kinetic, 0.01 * o.first.kinetic) << "not at rest";
}

// A long run: 3000 steps (0.6 s) of a small sand pile (800 particles) falling, spreading and
// coming to rest; E <= E_0 (1 + 1e-3) all along, almost at rest at the end.
TEST(Stability, LongRun3000Steps) {
  SandScene s;
  s.bodies = "  - {shape: box, lower: [0.25, 0.1], upper: [0.35, 0.3], material: sand, particles_per_cell: 4}\n";
  Simulation<2> sim(world(), s.parse("sand-long"));
  Limits lim;
  lim.every = 50;
  const Outcome o = runCase(sim, 3000, lim, "long run");
  ASSERT_TRUE(o.ok);
  EXPECT_GE(o.steps, 2000);
  EXPECT_LT(o.last.kinetic, 0.01 * o.first.total_energy()) << "not settled";
}

// Heat only: two materials side by side with conductivities 1 and 1e6 W/(m K) (contrast 1e6), a
// 200 K jump between them, insulated walls, dt = 1e6 x the explicit limit rho c dx^2 / (2 D kappa_max)
// of the conductive one. For each integrator: every solve converges (no NumericalError, finite
// residual, iterations > 0), temperatures stay finite and within [T_min - 100 K, T_max + 100 K]
// (the quadratic MLS operator has no maximum principle; ~15 K undershoot is normal), and the
// thermal energy is conserved: |E - E_0| <= 1e-7 E_0 (Crank-Nicolson: energy error ~ rtol dt|H theta|).
TEST(Stability, HeatContrast1e6HugeTimeStep) {
  const double dx = 0.02, rhoC = 1000.0 * 1000.0, kappaMax = 1.0e6;
  const double explicitLimit = rhoC * dx * dx / (2 * 2 * kappaMax);
  const double dt = 1.0e6 * explicitLimit;
  for (const std::string integrator : {"backward_euler", "bdf2", "crank_nicolson"}) {
    std::ostringstream os;
    os.precision(17);
    os << "dimension: 2\ndomain: {lower: [0, 0], upper: [1, 0.5], dx: " << dx << "}\nkernel: quadratic\n"
       << "time: {end: " << 100 * dt << ", dt_max: " << dt << "}\neffects: [heat]\nmaterials:\n"
       << "  - {name: insulator, model: fixed_corotated, density: 1000, youngs_modulus: 1.0e6, poisson_ratio: 0.3, "
          "specific_heat: 1000, conductivity: 1}\n"
       << "  - {name: conductor, model: fixed_corotated, density: 1000, youngs_modulus: 1.0e6, poisson_ratio: 0.3, "
          "specific_heat: 1000, conductivity: 1.0e6}\n"
       << "bodies:\n"
       << "  - {shape: box, lower: [0.1, 0.1], upper: [0.5, 0.4], material: insulator, particles_per_cell: 4, temperature: 300}\n"
       << "  - {shape: box, lower: [0.5, 0.1], upper: [0.9, 0.4], material: conductor, particles_per_cell: 4, temperature: 500}\n"
       << "heat: {integrator: " << integrator << ", dt: " << dt << "}\noutput: {write: false}\n";
    Simulation<2> sim(world(), parseScene(os.str(), "heat-contrast-" + integrator));
    const std::string name = "heat contrast 1e6, " + integrator;
    Limits lim;
    lim.checkEnergy = false;  // conservation is checked below, both ways
    lim.every = 1;
    int worstIterations = 0;
    bool solvesOk = true;
    const FieldId T = sim.particles().find("temperature");
    ASSERT_GE(T, 0);
    double tmin = HUGE_VAL, tmax = -HUGE_VAL;  // over the whole run
    double firstRange = 0, lastRange = 0;        // max - min after the first and the last step
    long seen = 0;
    auto watch = [&](Simulation<2>& s) {
      const HeatStepReport& r = s.heatReport();
      worstIterations = std::max(worstIterations, r.iterations);
      if (!(r.iterations > 0 && std::isfinite(r.residual))) solvesOk = false;
      const double* t = s.particles().data(T);
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (std::size_t p = 0; p < s.particles().size(); ++p) {
        lo = std::min(lo, t[p]);
        hi = std::max(hi, t[p]);
      }
      lo = globalMin(lo);
      hi = globalMax(hi);
      tmin = std::min(tmin, lo);
      tmax = std::max(tmax, hi);
      (seen++ == 0 ? firstRange : lastRange) = hi - lo;
    };
    const Outcome o = runCase<2>(sim, 20, lim, name.c_str(), dt, watch);
    ASSERT_TRUE(o.ok);
    EXPECT_TRUE(solvesOk) << name << ": a solve reported no iterations or a non-finite residual";
    // Backward Euler and BDF2 are L-stable: over/undershoots stay within 100 K of the initial
    // range. Crank-Nicolson is only A-stable: at 1e6 explicit limits its stiff modes flip sign
    // each step without decaying (amplification -> -1), so it may overshoot further; it must not
    // grow: the range after the last step is at most the range after the first.
    const double margin = integrator == "crank_nicolson" ? 200 : 100;
    EXPECT_GT(tmin, 300 - margin) << name;
    EXPECT_LT(tmax, 500 + margin) << name;
    EXPECT_LE(lastRange, firstRange * (1 + 1e-9)) << name << ": the temperature range grew";
    const double E0 = o.first.thermal, E1 = o.last.thermal;
    const double drift = std::abs(E1 - E0) / E0;
    int rank = 0;
    MPI_Comm_rank(world(), &rank);
    if (rank == 0)
      std::printf("%s: dt = %.3g s (%.0e explicit limits), worst KSP iterations %d, T in [%.2f, %.2f] K, "
                  "range after step 1 %.2f K, after step 20 %.2f K, energy drift %.2e\n",
                  name.c_str(), dt, dt / explicitLimit, worstIterations, tmin, tmax, firstRange, lastRange, drift);
    EXPECT_LT(drift, 1e-7) << name;
  }
}

// The implicit integrator (time.integrator: implicit) on the hard cases its large steps meet: its
// step comes from the motion alone (cfl 0.5 of max |v|, dt_max 2e-3 s, 10x the explicit cases'),
// backward Euler dissipates, so every case is held to the same checks and E <= E_0 (1 + 1e-3).
const char* kImplicitTime = "{end: 10.0, cfl: 0.5, dt_max: 2.0e-3, integrator: implicit}";

void reportNewton(const Simulation<2>& sim, const char* name) {
  int rank = 0;
  MPI_Comm_rank(world(), &rank);
  const NewtonReport& n = *sim.newton();
  if (rank == 0)
    std::printf("%s: %ld implicit solves, %.2f Newton and %.1f Krylov iterations per step, %ld retries\n", name,
                n.solves, double(n.newton) / std::max(1L, n.solves), double(n.krylov) / std::max(1L, n.solves),
                n.retries);
}

// A fast impact: sand thrown at 10 m/s into a sticky wall; the motion sets the step (a particle
// crosses half a cell per step), and the wall must stop it within the solve's constraints.
TEST(Stability, ImplicitFastImpact) {
  SandScene s;
  s.time = kImplicitTime;
  s.gravity = false;
  s.bodies = "  - {shape: box, lower: [0.1, 0.2], upper: [0.3, 0.4], material: sand, particles_per_cell: 9, velocity: [-10, 0]}\n";
  s.boundaries = "{default: {type: separating, friction: 0.5}, x_lower: {type: sticky}}";
  Simulation<2> sim(world(), s.parse("implicit-impact"));
  const Outcome o = runCase(sim, 400, Limits{}, "implicit: sand at 10 m/s into a sticky wall", 0, {}, 0.2);
  ASSERT_TRUE(o.ok);
  reportNewton(sim, "implicit impact");
  EXPECT_LT(o.last.kinetic, 0.2 * o.first.kinetic) << "the wall did not stop it";
}

// A stiffness contrast of 1e4: a soft elastic block (E = 1e5 Pa) resting on a stiff one (1e9 Pa)
// on a sticky floor, under gravity. The stiff block's explicit step would be 1e-6 s.
TEST(Stability, ImplicitStiffnessContrast1e4) {
  SandScene s;
  s.time = kImplicitTime;
  s.plasticity = false;
  s.materials = "  - {name: soft, model: stvk_hencky, density: 1000, youngs_modulus: 1.0e5, poisson_ratio: 0.3}\n"
                "  - {name: stiff, model: stvk_hencky, density: 2000, youngs_modulus: 1.0e9, poisson_ratio: 0.3}\n";
  s.bodies = "  - {shape: box, lower: [0.2, 0.02], upper: [0.4, 0.12], material: stiff, particles_per_cell: 4}\n"
             "  - {shape: box, lower: [0.25, 0.12], upper: [0.35, 0.22], material: soft, particles_per_cell: 4}\n";
  Simulation<2> sim(world(), s.parse("implicit-contrast"));
  const Outcome o = runCase(sim, 300, Limits{}, "implicit: stiffness contrast 1e4", 0, {}, 0.3);
  ASSERT_TRUE(o.ok);
  reportNewton(sim, "implicit contrast");
  EXPECT_GT(o.minY, 0.01);
}

// Nearly massless nodes: one jittered particle per cell, so the stencils' edge nodes get weights
// down to ~1e-6 of a particle's mass, in a column dropped onto the floor.
TEST(Stability, ImplicitNearlyMasslessNodes) {
  SandScene s;
  s.time = kImplicitTime;
  s.bodies = "  - {shape: box, lower: [0.25, 0.3], upper: [0.35, 0.5], material: sand, particles_per_cell: 1, jitter: true}\n";
  Simulation<2> sim(world(), s.parse("implicit-sparse"));
  const Outcome o = runCase<2>(sim, 600, Limits{}, "implicit: one jittered particle per cell, dropped", 0, {}, 0.5);
  ASSERT_TRUE(o.ok);
  reportNewton(sim, "implicit sparse drop");
  EXPECT_LT(o.last.kinetic, 0.05 * o.first.total_energy()) << "not settled";
}

}  // namespace
}  // namespace caldera
