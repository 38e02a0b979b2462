#include "sim/simulation.hpp"

#include "sim/step_sizes.hpp"

#include "core/error.hpp"
#include "core/isa.hpp"
#include "core/petsc_check.hpp"
#include "grid/particle_order.hpp"
#include "io/checkpoint.hpp"
#include "io/checkpoint_state_checks.hpp"
#include "io/output.hpp"
#include "io/output_lock.hpp"
#include "parallel/metis_partition.hpp"
#include "parallel/migration.hpp"
#include "particles/seeding.hpp"
#include "physics/grid_velocity.hpp"
#include "physics/thermomechanics.hpp"
#include "sim/stop_request.hpp"
#include "sim/unused_options.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <ostream>
#include <sstream>

namespace caldera {
namespace {

template <int D> Vec<D> toVec(const Vector& v) {
  Vec<D> out = Vec<D>::Zero();
  for (int a = 0; a < D && a < static_cast<int>(v.size()); ++a) out[a] = v[a];
  return out;
}

int commSize(MPI_Comm comm) {
  int size;
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  return size;
}

}  // namespace

// The fields a scene's particles carry: the state every scene has (Particles) and what the enabled
// effects add, in a fixed order (checkpoints list them in this order).
template <int D>
SceneFields<D> addSceneFields(const Scene& scene, const std::vector<Material>& materials, Particles<D>& P) {
  SceneFields<D> f;
  if (scene.has(Effect::Mechanics)) {
    f.mechanics = MomentumFields<D>{P.add("F", D * D, FieldKind::Real, "1"), P.add("C", D * D, FieldKind::Real, "1/s"),
                                    P.add("stress", D * D, FieldKind::Real, "Pa")};
    f.waveSpeed = P.add("wave_speed", 1, FieldKind::Real, "m/s");
    bool sand = false;
    for (const auto& m : materials) sand |= m.yield.has_value();
    if (sand) {
      f.plasticStrain = P.add("plastic_strain", 1, FieldKind::Real, "1");
      f.returnCase = P.add("return_case", 1, FieldKind::Integer, "1");
    }
    bool correction = false;
    for (const auto& m : materials) correction |= m.yield && m.spec->volume_correction;
    if (correction) f.dilation = P.add("dilation", 1, FieldKind::Real, "1");  // ln J_P stored at the tip
  }
  if (scene.has(Effect::Heat)) f.temperature = P.add("temperature", 1, FieldKind::Real, "K");
  if (scene.has(Effect::PhaseChange)) {
    f.latentHeat = P.add("latent_heat", 1, FieldKind::Real, D == 2 ? "J/m" : "J");  // L m f; 2D: per metre of depth
    f.liquidFraction = P.add("liquid_fraction", 1, FieldKind::Real, "1");
  }
  // The heat solver's own fields (the affine transfer's gradient, BDF2's history); HeatConduction
  // finds them here, so a restore and the memory estimate see them.
  if (scene.has(Effect::Heat) && scene.heat.transfer == HeatTransfer::Affine)
    P.add("temperature_gradient", D, FieldKind::Real, "K/m");
  if (scene.has(Effect::Heat) && scene.heat.integrator == HeatIntegrator::BDF2)
    P.add("temperature_previous", 1, FieldKind::Real, "K");
  return f;
}

int particleDoubles(const Scene& scene) {
  const std::vector<Material> materials = resolveMaterials(scene);
  if (scene.dimension == 2) {
    Particles<2> P;
    addSceneFields<2>(scene, materials, P);
    return P.doublesPerParticle();
  }
  Particles<3> P;
  addSceneFields<3>(scene, materials, P);
  return P.doublesPerParticle();
}

ParticleBudget particleBudget(const Scene& scene) {
  ParticleBudget b;
  for (std::uint64_t n : countParticles(scene)) b.particles += n;
  b.doubles_per_particle = particleDoubles(scene);
  return b;
}

template <int D>
Simulation<D>::Simulation(MPI_Comm comm, const Scene& scene, Blank)
    : comm_(comm),
      size_(commSize(comm)),
      scene_(scene),
      materials_(resolveMaterials(scene_)),  // scene_: Material::spec points into it
      lattice_(toVec<D>(scene.lower), toVec<D>(scene.upper), scene.dx, scene.block_size),
      partition_(size_),
      grid_(comm, lattice_) {
  CALDERA_MPI(MPI_Comm_rank(comm, &rank_));
  if (scene.dimension != D) throw InputError(scene.file + ": scene is " + std::to_string(scene.dimension) + "D");
  if (scene.has(Effect::Gravity)) gravity_ = toVec<D>(scene.gravity);
  heatEvery_ = scene.heat.every > 0 ? scene.heat.every : kDefaultHeatEvery;
  const SceneFields<D> f = addSceneFields<D>(scene_, materials_, P_);  // fields of the enabled effects only
  mechanics_ = f.mechanics;
  waveSpeed_ = f.waveSpeed;
  temperature_ = f.temperature;
  latentHeat_ = f.latentHeat;
  liquidFraction_ = f.liquidFraction;
  if (mechanics_) {
    const ConstitutiveFields c{mechanics_->F, mechanics_->stress, waveSpeed_, f.plasticStrain, f.returnCase, f.dilation};
    response_ = std::make_unique<ConstitutiveResponse<D>>(comm_, scene_, materials_, c, temperature_, liquidFraction_);
    momentum_ = std::make_unique<MomentumIntegrator<D>>(comm_, scene_, grid_, *mechanics_, *response_, timers_);
  }
}

template <int D>
Simulation<D>::Simulation(MPI_Comm comm, const Scene& scene) : Simulation(comm, scene, Blank{}) {
  seedBodies<D>(comm_, scene_, P_, temperature_);
  if (mechanics_) {
    Mat<D>* F = P_.template as<Mat<D>>(mechanics_->F);
    for (std::size_t p = 0; p < P_.size(); ++p) F[p].setIdentity();
  }
  // A moving body reaching into a wall layer would be pushed out onto the wall plane at the first
  // step. (Particles that do not move may sit in the layer: a heat-only body on a heated floor.)
  if (mechanics_) {
    const WallPlanes<D> planes(scene_);
    long inLayers = 0;
    for (std::size_t p = 0; p < P_.size(); ++p) inLayers += !planes.inside(P_.template as<Vec<D>>(P_.x)[p]);
    CALDERA_MPI(MPI_Allreduce(MPI_IN_PLACE, &inLayers, 1, MPI_LONG, MPI_SUM, comm_));
    if (inLayers > 0) throw InputError(bodyBehindWallPlanes(inLayers));
  }

  setUp();
  if (mechanics_) {  // the stress of the seeded state (set-up, not a step: no stage time)
    response_->update(P_, 0.0, [&](auto& update) {
      for (std::size_t p = 0; p < P_.size(); ++p) update(p);
    });
  }
}

template <int D>
Simulation<D>::Simulation(MPI_Comm comm, const Scene& scene, const std::string& checkpoint)
    : Simulation(comm, scene, Blank{}) {
  restore(checkpoint);
}

template <int D>
void Simulation<D>::setUp() {
  partitionAndDistribute();
  activateGrid();
  if (temperature_ >= 0)
    heat_ = std::make_unique<HeatConduction<D>>(comm_, HeatSetup::of(scene_), P_, temperature_, mechanics_ ? mechanics_->F : -1);
}

template <int D>
Simulation<D>::~Simulation() = default;

template <int D>
std::string Simulation<D>::bodyBehindWallPlanes(long count) const {
  // Names the first box or sphere that crosses a plane (else the first particles file).
  const WallPlanes<D> planes(scene_);
  std::size_t culprit = scene_.bodies.size();
  for (std::size_t b = 0; b < scene_.bodies.size() && culprit == scene_.bodies.size(); ++b) {
    const BodySpec& body = scene_.bodies[b];
    for (int a = 0; a < D && body.shape != Shape::File; ++a) {
      const bool sphere = body.shape == Shape::Sphere;
      const double lo = sphere ? body.center[a] - body.radius : body.lower[a];
      const double hi = sphere ? body.center[a] + body.radius : body.upper[a];
      if (lo < planes.lower[a] || hi > planes.upper[a]) culprit = b;
    }
  }
  for (std::size_t b = 0; b < scene_.bodies.size() && culprit == scene_.bodies.size(); ++b)
    if (scene_.bodies[b].shape == Shape::File) culprit = b;
  std::ostringstream os;
  os << scene_.file;
  if (culprit < scene_.bodies.size()) os << ":" << scene_.bodies[culprit].line << ": bodies[" << culprit << "]";
  os << ": " << count << " particles start behind a wall plane (boundaries.cells = " << scene_.boundary_cells
     << " node rows of " << scene_.dx << " m); bodies must lie in";
  for (int a = 0; a < D; ++a) os << (a ? " x " : " ") << "[" << planes.lower[a] << ", " << planes.upper[a] << "]";
  return os.str();
}

template <int D>
std::vector<int> Simulation<D>::distribute() {
  auto t = timers_.scope(Stage::Migration);
  Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  // Particles stay on the fluid side of the wall planes. One that got so far past a plane that its
  // stencil left the lattice (width/2 - 1 cells from a face) is counted: the stability suite asserts
  // that this never happens.
  const WallPlanes<D> planes(scene_);
  const double reach = (0.5 * kernelWidth() - 1) * lattice_.dx;
  const Vec<D> lo = lattice_.lower.array() + reach, hi = toVec<D>(scene_.upper).array() - reach;
  std::vector<int> destination(P_.size());
  // Positions change only in G2P and here, so this is where the grid reuse learns whether a
  // particle left its base block or changed the +1 neighbours its stencil reaches (gridCurrent).
  const int width = kernelWidth();
  const int* block = grid_.particleBlock().data();
  const bool check = !gridStale_ && reach_.size() == P_.size() && grid_.particleBlock().size() == P_.size();
  bool moved = false;
  for (std::size_t p = 0; p < P_.size(); ++p) {
    if ((x[p].array() < lo.array()).any() || (x[p].array() >= hi.array()).any()) ++escaped_;
    if (mechanics_) planes.hold(x[p]);
    const IVec<D> base = grid_.baseNode(x[p], width);
    const BlockKey key = grid_.blockOf(base);
    destination[p] = partition_.owner(key);
    if (check && !moved) moved = key != grid_.blockKey(block[p]) || grid_.reachBits(base, width) != reach_[p];
  }
  if (moved || !check) gridStale_ = true;
  const MigrationReport m = migrate(comm_, P_, destination);
  migrated_ += m.sent;
  if (m.sent > 0) gridStale_ = true;  // receivers see a changed count in gridCurrent()
  return m.peers;
}

template <int D>
void Simulation<D>::partitionAndDistribute() {
  // The curve over the blocks the particles are in where they were read or seeded; once each block
  // is on one rank, the scene's partitioner from the exact counts (as any later rebalance).
  partition_ = Partition::spaceFillingCurve(comm_, blockWeights());
  gridStale_ = true;  // new particles (a restore) or a new partition
  distribute();
  if (size_ > 1) rebalance();
}

template <int D>
std::vector<std::pair<BlockKey, double>> Simulation<D>::blockWeights() const {
  std::unordered_map<BlockKey, double> weight;
  const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  for (std::size_t p = 0; p < P_.size(); ++p) weight[grid_.blockOf(grid_.baseNode(x[p], kernelWidth()))] += 1;
  return {weight.begin(), weight.end()};
}

template <int D>
RebalanceReport Simulation<D>::rebalance() {
  const double start = MPI_Wtime();
  const auto blocks = blockWeights();
  const int face = std::max(1, grid_.nodesPerBlock() / lattice_.B);
  RebalanceReport r;
  r.imbalance_before = partitionQuality<D>(comm_, blocks, partition_, face).imbalance;
  Partition next = Partition::spaceFillingCurve(comm_, blocks);
  if (scene_.partitioner == Partitioner::Metis) next.assign(metisOwners<D>(comm_, Partition::gather(comm_, blocks), partition_, face));
  partition_ = std::move(next);
  gridStale_ = true;
  const PartitionQuality q = partitionQuality<D>(comm_, blocks, partition_, face);
  r.imbalance_after = q.imbalance;
  r.edge_cut = q.edge_cut;
  const std::size_t before = migrated_;
  distribute();
  const long moved = static_cast<long>(migrated_ - before);
  long total = 0;
  CALDERA_MPI(MPI_Allreduce(&moved, &total, 1, MPI_LONG, MPI_SUM, comm_));
  r.moved = total;
  r.seconds = MPI_Wtime() - start;
  ++rebalances_;
  lastRebalance_ = r;
  return r;
}

template <int D>
void Simulation<D>::maybeRebalance() {
  constexpr int kCheckEvery = 20;  // steps between checks of the cost
  if (size_ == 1 || step_ % kCheckEvery != 0) return;
  // The partition's own cost model (particles and blocks per rank), not measured times: the
  // decision, and with it the order of every sum, is the same in every run of the scene.
  double mine = 0, worst = 0, sum = 0;
  for (const auto& b : blockWeights()) mine += blockCost(b.second);
  CALDERA_MPI(MPI_Allreduce(&mine, &worst, 1, MPI_DOUBLE, MPI_MAX, comm_));
  CALDERA_MPI(MPI_Allreduce(&mine, &sum, 1, MPI_DOUBLE, MPI_SUM, comm_));
  if (sum <= 0 || worst / (sum / size_) <= scene_.rebalance_threshold) return;
  rebalance();
}

template <int D>
void Simulation<D>::sortParticles() {
  sortCanonically(grid_, P_, kernelWidth());  // P2G sums in this order (grid/particle_order.hpp)
}

template <int D>
bool Simulation<D>::gridCurrent() const {
  // distribute() marks the grid stale when a particle left its block or reach (or changed rank).
  int same = !gridStale_ && !alwaysRebuild_ && reach_.size() == P_.size();
  int all = 0;  // ghosts depend on the neighbours' particles: rebuild everywhere or nowhere
  CALDERA_MPI(MPI_Allreduce(&same, &all, 1, MPI_INT, MPI_LAND, comm_));
  return all;
}

template <int D>
void Simulation<D>::activateGrid() {
  auto t = timers_.scope(Stage::Activate);
  if (gridCurrent()) return;
  sortParticles();
  const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  grid_.activate(x, P_.size(), kernelWidth(), partition_);
  reach_.resize(P_.size());
  for (std::size_t p = 0; p < P_.size(); ++p) reach_[p] = grid_.reachBits(grid_.baseNode(x[p], kernelWidth()), kernelWidth());
  gridStale_ = false;
  ++gridRebuilds_;
}

template <int D>
double Simulation<D>::stableTimeStep() const {
  // One pass: the fastest particle and wave speed for the CFL limit, and a probe that sums every
  // value a step reads, so that a NaN or infinity anywhere (std::max would drop a NaN) shows up.
  const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  const Vec<D>* v = P_.template as<Vec<D>>(P_.v);
  const double* c = waveSpeed_ >= 0 ? P_.data(waveSpeed_) : nullptr;
  const double* theta = temperature_ >= 0 ? P_.data(temperature_) : nullptr;
  double v2max = 0, cmax = 0, probe = 0;
  for (std::size_t p = 0; p < P_.size(); ++p) {
    const double v2 = v[p].squaredNorm();
    v2max = std::max(v2max, v2);
    probe += x[p].sum() + v2;
    if (c) {
      cmax = std::max(cmax, c[p]);
      probe += c[p];
    }
    if (theta) probe += theta[p];
  }
  // Reduced together: the fastest particle, the stiffest one (separately: max over ranks of v + c
  // would depend on whether they share a rank, and so would dt) and, negated so that MAX finds the
  // smallest, 4 id + field of the first non-finite value (found by a second pass only when the
  // probe says there is one).
  enum Bad { Position, Velocity, WaveSpeed, Temperature };
  static const char* kBadNames[] = {"position", "velocity", "wave_speed", "temperature"};
  double local[3] = {std::sqrt(v2max), cmax, -HUGE_VAL}, global[3];
  if (!std::isfinite(probe)) {
    const double* id = P_.data(P_.id);
    for (std::size_t p = 0; p < P_.size(); ++p) {
      const int bad = !std::isfinite(x[p].sum())                ? Position
                      : !std::isfinite(v[p].squaredNorm())      ? Velocity
                      : c && !std::isfinite(c[p])               ? WaveSpeed
                      : theta && !std::isfinite(theta[p])       ? Temperature
                                                                : -1;
      if (bad >= 0) local[2] = std::max(local[2], -(4 * id[p] + bad));
    }
  }
  CALDERA_MPI(MPI_Allreduce(local, global, 3, MPI_DOUBLE, MPI_MAX, comm_));
  if (global[2] > -HUGE_VAL) {
    const double key = -global[2];
    const long id = static_cast<long>(std::floor(key / 4));
    const int field = static_cast<int>(key - 4.0 * id);
    throw NumericalError("step " + std::to_string(step_) + ", t = " + std::to_string(time_) + ": particle " +
                         std::to_string(id) + " has a non-finite " + kBadNames[field] +
                         (field == WaveSpeed ? " (its deformation gradient or stress went bad)" : ""));
  }
  if (!mechanics_) return scene_.heat.dt > 0 ? scene_.heat.dt : scene_.dt_max;
  // Backward Euler is stable at any step: only the motion limits it (a particle crosses at most
  // cfl cells), not the elastic wave speed.
  const bool implicit = scene_.momentum_integrator == MomentumIntegration::Implicit;
  const double speed = global[0] + (implicit ? 0.0 : global[1]);
  return std::min(scene_.dt_max, speed > 0 ? scene_.cfl * scene_.dx / speed : scene_.dt_max);
}

template <int D>
double Simulation<D>::step(double dt, bool syncHeat) {
  const double requested = dt;
  if (momentum_) {
    activateGrid();                     // the blocks the particle stencils touch
    momentum_->toGrid(P_, dt);          // P2G: mass and momentum
    dt = momentum_->solveGrid(P_, dt);  // the grid velocities at t + dt (walls included)
  }
  if (heat_ && heatDue(dt, syncHeat && dt == requested)) solveHeat(momentum_ != nullptr);
  if (latentHeat_ >= 0) {
    auto t = timers_.scope(Stage::Couplings);
    changePhase<D>(materials_, P_, temperature_, latentHeat_, liquidFraction_);
  }
  if (momentum_) momentum_->toParticles(P_, dt);  // G2P, F, and the constitutive update
  time_ += dt;
  ++step_;
  particleSteps_ += static_cast<long>(P_.size());
  if (momentum_) {
    migrationPeers_ = distribute();  // particles that left this rank's blocks
    maybeRebalance();
  }
  return dt;
}

template <int D>
void Simulation<D>::holdOutputLock(std::unique_ptr<OutputLock> lock) {
  lock_ = std::move(lock);
}

template <int D>
void Simulation<D>::solveHeat(bool moving) {
  // Heat's own step: all the time since its last solve.
  auto t = timers_.scope(Stage::Heat);
  heatReport_ = heat_->advance(grid_, heatLag_, step_, moving);
  heatIterations_ += heatReport_.iterations;
  ++heatSolves_;
  heatLag_ = 0;
  heatLagSteps_ = 0;
}

template <int D>
bool Simulation<D>::heatDue(double dt, bool sync) {
  heatLag_ += dt;
  ++heatLagSteps_;
  if (!mechanics_ || sync) return true;
  if (scene_.heat.dt > 0) return heatLag_ >= (1 - 1e-9) * scene_.heat.dt;
  return heatLagSteps_ >= heatEvery_;
}

template <int D>
Totals Simulation<D>::totals() const {
  const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  const Vec<D>* v = P_.template as<Vec<D>>(P_.v);
  const double* m = P_.data(P_.mass);
  const double* V0 = P_.data(P_.volume0);
  const double* material = P_.data(P_.material);
  // APIC carries angular momentum in C as well: L_p = m (x x v + s eps:C^T), s = D_p / I.
  const int order = static_cast<int>(scene_.kernel);
  const double s = order == 2 ? scene_.dx * scene_.dx / 4 : order == 3 ? scene_.dx * scene_.dx / 3 : 0;
  double local[12] = {0};
  for (std::size_t p = 0; p < P_.size(); ++p) {
    Eigen::Vector3d x3 = Eigen::Vector3d::Zero(), v3 = Eigen::Vector3d::Zero();
    x3.head<D>() = x[p];
    v3.head<D>() = v[p];
    Eigen::Vector3d L = m[p] * x3.cross(v3);
    if (mechanics_) {
      const Mat<D>& C = P_.template as<Mat<D>>(mechanics_->C)[p];
      if constexpr (D == 2) {
        L[2] += m[p] * s * (C(1, 0) - C(0, 1));
      } else {
        L[0] += m[p] * s * (C(2, 1) - C(1, 2));
        L[1] += m[p] * s * (C(0, 2) - C(2, 0));
        L[2] += m[p] * s * (C(1, 0) - C(0, 1));
      }
      local[10] += V0[p] * energyDensity<D>(materials_[static_cast<int>(material[p])].elasticity,
                                            P_.template as<Mat<D>>(mechanics_->F)[p]);
    }
    local[0] += m[p];
    for (int a = 0; a < 3; ++a) {
      local[1 + a] += m[p] * v3[a];
      local[4 + a] += L[a];
    }
    if (latentHeat_ >= 0) local[11] += P_.data(latentHeat_)[p];
    local[7] += 0.5 * m[p] * v[p].squaredNorm();
    local[8] -= m[p] * gravity_.dot(x[p]);
    local[9] += 1;
  }
  double global[12];
  CALDERA_MPI(MPI_Allreduce(local, global, 12, MPI_DOUBLE, MPI_SUM, comm_));
  Totals t;
  t.mass = global[0];
  t.momentum = Eigen::Vector3d(global[1], global[2], global[3]);
  t.angular_momentum = Eigen::Vector3d(global[4], global[5], global[6]);
  t.kinetic = global[7];
  t.potential = global[8];
  t.particles = static_cast<Index>(std::llround(global[9]));
  t.elastic = global[10];
  t.latent = global[11];
  if (heat_) t.thermal = heat_->thermalEnergy() + t.latent;
  return t;
}

template <int D>
void Simulation<D>::writeFrame(int frame) {
  if (!writer_) return;
  auto t = timers_.scope(Stage::Output);
  writer_->write(P_, time_, step_, frame);
}

template <int D>
void Simulation<D>::checkpoint(const std::string& path) const {
  CheckpointState state{time_, step_, lastDt_, frame_, std::nullopt};
  if (heat_) {
    state.heat = heat_->history(mechanics_.has_value());  // mechanics moves particles after every solve
    state.heat->plastic_heat = plasticHeat();
    state.heat->heat_lag = heatLag_;
    state.heat->heat_lag_steps = heatLagSteps_;
  }
  writeCheckpoint<D>(comm_, path, P_, state, hashScene(scene_.text));
}

template <int D>
void Simulation<D>::restore(const std::string& path) {
  Checkpoint<D> c = readCheckpoint<D>(comm_, path, hashScene(scene_.text));
  const auto& mine = P_.fields();
  const auto& theirs = c.particles.fields();
  bool same = mine.size() == theirs.size();
  for (std::size_t f = 0; same && f < mine.size(); ++f)
    same = mine[f].name == theirs[f].name && mine[f].components == theirs[f].components;
  if (!same) throw InputError(path + ": the checkpoint's particle fields do not match this scene's effects");
  checkRestoredState<D>(comm_, path, c.particles, lattice_.lower, toVec<D>(scene_.upper),
                        static_cast<int>(materials_.size()));
  if (temperature_ >= 0 && !c.state.heat) throw InputError(path + ": the checkpoint holds no heat state (group /heat)");
  checkCheckpointState(path, c.state, scene_);
  P_ = std::move(c.particles);
  time_ = c.state.time;
  step_ = c.state.step;
  lastDt_ = c.state.dt;
  frame_ = c.state.frame;
  setUp();  // stress and wave speed are part of the state: nothing is recomputed
  if (heat_) {
    heat_->restoreHistory(*c.state.heat);
    if (response_) response_->restorePlasticHeat(c.state.heat->plastic_heat);
    heatLag_ = c.state.heat->heat_lag;
    heatLagSteps_ = static_cast<long>(c.state.heat->heat_lag_steps);
  }
}

template <int D>
bool Simulation<D>::run(std::ostream& out) {
  const double frameTime = scene_.end_time / scene_.frames;
  const double start = MPI_Wtime();
  auto say = [&](const std::string& s) {
    if (rank_ == 0) out << s << std::flush;
  };
  {
    std::ostringstream os;
    const Totals t = totals();
    os << "caldera: " << D << "D, " << t.particles << " particles on " << size_ << " rank(s), effects:";
    for (Effect e : scene_.effects) os << ' ' << effectName(e);
    if (step_ > 0) os << "; restarted at t = " << time_ << ", step " << step_;
    os << "\n";
    say(os.str());
  }
  // Set-up ends here. The heat solver is built once (operator and preconditioner) so that every
  // option it will read has been read; an option of Caldera's that nothing read is then an error.
  // The output directory is created only after that: a run refused during set-up (a bad option, a
  // missing checkpoint) leaves nothing behind.
  if (heat_ && heat_->operatorMatrix(grid_, 1, 1, scene_.dt_max))
    CALDERA_PETSC_AS(NumericalError, KSPSetUp(heat_->solver()));
  refuseUnusedOptions(false, heat_ ? heat_->solver() : nullptr);
  if (!lock_ && (scene_.write_output || scene_.checkpoint_every_frames > 0))
    lock_ = std::make_unique<OutputLock>(comm_, scene_.output_directory, out);
  if (scene_.write_output) writer_ = std::make_unique<FrameWriter<D>>(comm_, scene_.output_directory);
  if (step_ == 0) writeFrame(0);
  const int firstFrame = frame_ + 1;
  const double startTime = time_;
  const long startStep = step_;
  StepSizes runSteps(false);  // this run's steps, for the summary
  bool solveOptionsChecked = false;  // options read only during a solve are checked after the first one
  const long solvesBefore = heatSolves_;
  for (int frame = firstFrame; frame <= scene_.frames; ++frame) {
    const double target = frame * frameTime;
    const long firstStep = step_;
    const long heatIterationsBefore = heatIterations_, heatSolvesBefore = heatSolves_;
    const NewtonReport newtonBefore = newton() ? *newton() : NewtonReport{};
    StepSizes frameSteps(true);
    while (time_ < target - 1e-12 * frameTime) {
      // Take the rest of the frame when it is within 0.1 % of a stable step (no sliver steps).
      const double stable = stableTimeStep(), rest = target - time_;
      const double dt = rest <= 1.001 * stable ? rest : stable;
      if (dt < scene_.dt_min && target - time_ > scene_.dt_min)
        throw NumericalError("step " + std::to_string(step_) + ", t = " + std::to_string(time_) + ": dt = " +
                             std::to_string(dt) + " fell below time.dt_min");
      const double taken = step(dt, dt == rest);  // heat catches up at the end of a frame
      frameSteps.add(taken, taken == rest && taken < stable);
      runSteps.add(taken, taken == rest && taken < stable);
      const bool solved = (!heat_ || heatSolves_ > solvesBefore) && (!newton() || newton()->krylov > 0);
      if (!solveOptionsChecked && solved) {
        refuseUnusedOptions(true);
        solveOptionsChecked = true;
      }
      lastDt_ = taken;
      int stop = stopRequested() ? 1 : 0, anyStop = 0;
      CALDERA_MPI(MPI_Allreduce(&stop, &anyStop, 1, MPI_INT, MPI_MAX, comm_));
      if (anyStop) {
        checkpoint(checkpointPath());
        say("stopped by a signal at t = " + std::to_string(time_) + ", step " + std::to_string(step_) +
            "; checkpoint written to " + checkpointPath() + "\ncontinue with: caldera restart " + scene_.file +
            "\n");
        return false;
      }
    }
    frame_ = frame;
    writeFrame(frame);
    if (scene_.checkpoint_every_frames > 0 && frame % scene_.checkpoint_every_frames == 0) {
      auto t = timers_.scope(Stage::Output);
      checkpoint(checkpointPath());
    }
    const double wall = MPI_Wtime() - start;
    std::ostringstream os;
    os << std::setprecision(4) << "frame " << frame << "/" << scene_.frames << "  t " << time_ << "  dt "
       << frameSteps.median() << " (min " << frameSteps.smallest() << ")"
       << "  steps " << step_ - firstStep << "  particles " << totals().particles;
    if (heat_) os << "  heat solves " << heatSolves_ - heatSolvesBefore << "  ksp its " << heatIterations_ - heatIterationsBefore;
    if (newton())
      os << "  newton " << newton()->newton - newtonBefore.newton << "  krylov " << newton()->krylov - newtonBefore.krylov
         << (newton()->retries > newtonBefore.retries ? "  retries " + std::to_string(newton()->retries - newtonBefore.retries) : "");
    if (response_ && response_->sand()) os << "  projected " << plasticity().projected;
    const int done = frame - firstFrame + 1;
    os << "  wall " << wall << " s  eta " << wall / done * (scene_.frames - frame) << " s\n";
    say(os.str());
  }
  if (!solveOptionsChecked) refuseUnusedOptions(true);  // no solve ran (a free fall needs no Newton step)
  say(summary());
  {
    std::ostringstream os;
    os << std::setprecision(4) << "wall time " << MPI_Wtime() - start << " s (this run, after set-up); "
       << step_ - startStep << " steps over " << time_ - startTime << " s: dt min " << runSteps.smallest()
       << ", mean " << (step_ > startStep ? (time_ - startTime) / (step_ - startStep) : 0.0) << ", max "
       << runSteps.largest() << " s (min and max without the steps that only close a frame)\n";
    say(os.str());
  }
  return true;
}

template <int D>
std::string Simulation<D>::summary() const {
  double local[static_cast<int>(Stage::Count)], worst[static_cast<int>(Stage::Count)];
  for (int s = 0; s < static_cast<int>(Stage::Count); ++s) local[s] = timers_.seconds(static_cast<Stage>(s));
  CALDERA_MPI(MPI_Allreduce(local, worst, static_cast<int>(Stage::Count), MPI_DOUBLE, MPI_MAX, comm_));
  long ps = particleSteps_, totalPs = 0;
  CALDERA_MPI(MPI_Allreduce(&ps, &totalPs, 1, MPI_LONG, MPI_SUM, comm_));
  double total = 0;
  for (double s : worst) total += s;
  std::ostringstream os;
  os << "\nstage        seconds   share  (max over ranks)\n";
  for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
    os << std::left << std::setw(12) << stageName(static_cast<Stage>(s)) << std::right << std::fixed
       << std::setprecision(3) << std::setw(8) << worst[s] << std::setw(7) << std::setprecision(1)
       << (total > 0 ? 100 * worst[s] / total : 0) << "%"
       << (timers_.timedIn(static_cast<Stage>(s)) != static_cast<Stage>(s)
               ? std::string("  (in ") + stageName(timers_.timedIn(static_cast<Stage>(s))) + ")"
               : std::string())
       << "\n";
  const double stepSeconds = total - worst[static_cast<int>(Stage::Output)];
  os << std::defaultfloat << std::setprecision(4) << "steps " << step_ << ", particle-steps " << totalPs
     << ", particle-steps/s " << (stepSeconds > 0 ? totalPs / stepSeconds : 0) << " (" << size_ << " rank(s), "
     << isaName(activeIsa()) << " kernels)\n";
  if (heat_) {
    os << "heat: " << heatSolves_ << " solves";
    if (mechanics_)
      os << " (" << (scene_.heat.dt > 0 ? "heat.dt " + std::to_string(scene_.heat.dt) + " s"
                                        : "every " + std::to_string(heatEvery_) + " mechanics steps")
         << ")";
    os << ", operator " << heat_->operatorSummary() << "\n";
  }
  if (const NewtonReport* n = newton()) {
    const double solves = std::max<long>(n->solves, 1);
    os << "implicit: " << n->solves << " solves (" << hessianFormName(scene_.hessian) << " Hessian), Newton "
       << n->newton << " (" << n->newton / solves << " per step), Krylov " << n->krylov << " (" << n->krylov / solves
       << " per step), " << n->retries << " retries; Hessian " << worst[static_cast<int>(Stage::Hessian)]
       << " s, preconditioner " << worst[static_cast<int>(Stage::Preconditioner)] << " s\n";
  }
  if (writer_) os << "output: " << writer_->xdmfPath() << " (open in ParaView)\n";
  return os.str();
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace caldera
