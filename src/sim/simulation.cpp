#include "sim/simulation.hpp"

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/output.hpp"
#include "parallel/metis_partition.hpp"
#include "parallel/migration.hpp"
#include "particles/seeding.hpp"
#include "physics/grid_velocity.hpp"
#include "physics/thermomechanics.hpp"
#include "sim/stop_request.hpp"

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

template <int D>
Simulation<D>::Simulation(MPI_Comm comm, const Scene& scene)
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

  // Fields of the enabled effects only.
  if (scene.has(Effect::Mechanics)) {
    mechanics_ = MomentumFields<D>{P_.add("F", D * D, FieldKind::Real, "1"),
                                   P_.add("C", D * D, FieldKind::Real, "1/s"),
                                   P_.add("stress", D * D, FieldKind::Real, "Pa")};
    waveSpeed_ = P_.add("wave_speed", 1, FieldKind::Real, "m/s");
    bool sand = false;
    for (const auto& m : materials_) sand |= m.yield.has_value();
    if (sand) {
      plasticStrain_ = P_.add("plastic_strain", 1, FieldKind::Real, "1");
      returnCase_ = P_.add("return_case", 1, FieldKind::Integer, "1");
    }
  }
  if (scene.has(Effect::Heat)) temperature_ = P_.add("temperature", 1, FieldKind::Real, "K");
  if (scene.has(Effect::PhaseChange)) {
    latentHeat_ = P_.add("latent_heat", 1, FieldKind::Real, "J");
    liquidFraction_ = P_.add("liquid_fraction", 1, FieldKind::Real, "1");
  }
  for (const auto& m : scene.materials) anyTables_ |= !m.tables.empty();

  seedBodies<D>(comm, scene, P_, temperature_);
  if (mechanics_) {
    Mat<D>* F = P_.template as<Mat<D>>(mechanics_->F);
    for (std::size_t p = 0; p < P_.size(); ++p) F[p].setIdentity();
  }

  // Initial partition: the space-filling curve over the blocks holding particles, weighted by count.
  partition_ = Partition::spaceFillingCurve(blockWeights(), size_);
  distribute();
  if (scene.partitioner == "metis") rebalance();
  sortParticles();
  activateGrid();

  if (temperature_ >= 0) heat_ = std::make_unique<HeatConduction<D>>(comm, scene_, P_, temperature_);
  if (mechanics_) updateStress();
  if (scene.write_output) writer_ = std::make_unique<FrameWriter<D>>(comm, scene.output_directory);
}

template <int D>
Simulation<D>::~Simulation() = default;

template <int D>
int Simulation<D>::ownerOf(const Vec<D>& x) const {
  return partition_.owner(grid_.blockOf(grid_.baseNode(x, kernelWidth())));
}

template <int D>
void Simulation<D>::distribute() {
  auto t = timers_.scope(Stage::Migration);
  Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  // The walls keep particles inside; should one get past them, it is held at the last position
  // its stencil fits in (and counted: the stability suite asserts that this never happens).
  const Vec<D> lo = lattice_.lower.array() + lattice_.dx;
  const Vec<D> hi = toVec<D>(scene_.upper).array() - 1.001 * lattice_.dx;
  std::vector<int> destination(P_.size());
  for (std::size_t p = 0; p < P_.size(); ++p) {
    if ((x[p].array() < lo.array()).any() || (x[p].array() > hi.array()).any()) {
      x[p] = x[p].cwiseMax(lo).cwiseMin(hi);
      ++escaped_;
    }
    destination[p] = ownerOf(x[p]);
  }
  const std::size_t sent = migrate(comm_, P_, destination);
  migrated_ += sent;
  if (sent > 0) gridStale_ = true;  // receivers see a changed count in gridCurrent()
}

template <int D>
std::vector<std::pair<BlockKey, double>> Simulation<D>::blockWeights() const {
  std::unordered_map<BlockKey, double> weight;
  const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  for (std::size_t p = 0; p < P_.size(); ++p) weight[grid_.blockOf(grid_.baseNode(x[p], kernelWidth()))] += 1;
  return Partition::gather(comm_, {weight.begin(), weight.end()});
}

template <int D>
RebalanceReport Simulation<D>::rebalance() {
  const double start = MPI_Wtime();
  const auto blocks = blockWeights();
  const int face = std::max(1, grid_.nodesPerBlock() / lattice_.B);
  RebalanceReport r;
  r.imbalance_before = partitionQuality<D>(blocks, partition_, size_, face).imbalance;
  partition_ = scene_.partitioner == "metis" ? metisPartition<D>(comm_, blocks, size_, partition_, face)
                                             : Partition::spaceFillingCurve(blocks, size_);
  gridStale_ = true;
  const PartitionQuality q = partitionQuality<D>(blocks, partition_, size_, face);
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
  constexpr int kCheckEvery = 20;  // steps between checks of the measured cost
  if (size_ == 1 || step_ % kCheckEvery != 0) return;
  double cost = 0;
  for (Stage s : {Stage::P2G, Stage::Grid, Stage::Heat, Stage::G2P, Stage::Stress, Stage::Plasticity})
    cost += timers_.seconds(s);
  double mine = cost - costAtLastCheck_, worst = 0, sum = 0;
  costAtLastCheck_ = cost;
  CALDERA_MPI(MPI_Allreduce(&mine, &worst, 1, MPI_DOUBLE, MPI_MAX, comm_));
  CALDERA_MPI(MPI_Allreduce(&mine, &sum, 1, MPI_DOUBLE, MPI_SUM, comm_));
  const double measured = sum > 0 ? worst / (sum / size_) : 1;
  if (measured <= scene_.rebalance_threshold) return;
  rebalance();
  lastRebalance_.measured_imbalance = measured;
}

template <int D>
void Simulation<D>::sortParticles() {
  // Canonical order: by base block, then by id. P2G sums in this order, so the result depends only
  // on the state, not on its history (a restarted run repeats the straight one bit for bit).
  const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  const double* id = P_.data(P_.id);
  std::vector<std::pair<BlockKey, double>> key(P_.size());
  bool sorted = true;
  for (std::size_t p = 0; p < P_.size(); ++p) {
    key[p] = {grid_.blockOf(grid_.baseNode(x[p], kernelWidth())), id[p]};
    sorted = sorted && (p == 0 || key[p - 1] < key[p]);
  }
  if (sorted) return;
  std::vector<std::size_t> order(P_.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  P_.permute(order);
}

template <int D>
bool Simulation<D>::gridCurrent() const {
  int same = !gridStale_ && !alwaysRebuild_ && reach_.size() == P_.size();
  if (same) {
    const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
    const int* block = grid_.particleBlock().data();
    for (std::size_t p = 0; p < P_.size() && same; ++p) {
      const IVec<D> base = grid_.baseNode(x[p], kernelWidth());
      same = grid_.blockOf(base) == grid_.blockKey(block[p]) && grid_.reachBits(base, kernelWidth()) == reach_[p];
    }
  }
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
  if (!mechanics_) return scene_.heat.dt > 0 ? scene_.heat.dt : scene_.dt_max;
  const Vec<D>* v = P_.template as<Vec<D>>(P_.v);
  double vmax = 0;
  for (std::size_t p = 0; p < P_.size(); ++p) vmax = std::max(vmax, v[p].squaredNorm());
  double speed = std::sqrt(vmax) + maxWaveSpeed_, global = 0;
  if (!std::isfinite(speed)) speed = HUGE_VAL;  // NaN becomes infinity so the reduction sees it
  CALDERA_MPI(MPI_Allreduce(&speed, &global, 1, MPI_DOUBLE, MPI_MAX, comm_));
  if (!std::isfinite(global))
    throw NumericalError("step " + std::to_string(step_) + ", t = " + std::to_string(time_) +
                         ": a particle velocity or wave speed is not finite");
  return std::min(scene_.dt_max, global > 0 ? scene_.cfl * scene_.dx / global : scene_.dt_max);
}

template <int D>
void Simulation<D>::step(double dt) {
  const bool moving = mechanics_.has_value();
  if (moving) activateGrid();  // static particles keep the grid of the first step

  withKernel(static_cast<int>(scene_.kernel), [&](auto kernel) {
    using Kernel = decltype(kernel);
    if (mechanics_) {
      momentum_.assign(grid_.localNodes() * (D + 1), 0.0);
      {
        auto t = timers_.scope(Stage::P2G);
        transferMomentumToGrid<D, Kernel>(grid_, P_, *mechanics_, dt, momentum_.data());
      }
      auto t = timers_.scope(Stage::Halo);
      grid_.sumGhostsToOwners(momentum_.data(), D + 1);
    }
    if (heat_) {
      auto t = timers_.scope(Stage::Heat);
      heatReport_ = heat_->advance(grid_, dt, step_, moving);
      heatIterations_ += heatReport_.iterations;
    }
    if (latentHeat_ >= 0) changePhase();
    if (mechanics_) {
      {
        auto t = timers_.scope(Stage::Grid);
        updateGridVelocity<D>(grid_, scene_, gravity_, dt, momentum_.data());
      }
      {
        auto t = timers_.scope(Stage::Halo);
        grid_.copyOwnersToGhosts(momentum_.data(), D + 1);
      }
      auto t = timers_.scope(Stage::G2P);
      transferVelocityToParticles<D, Kernel>(grid_, P_, *mechanics_, dt, momentum_.data());
    }
  });
  time_ += dt;
  ++step_;
  particleSteps_ += static_cast<long>(P_.size());
  if (mechanics_) {
    distribute();
    maybeRebalance();
    updateStress();
  }
}

template <int D>
void Simulation<D>::updateStress() {
  const bool thermal = scene_.has(Effect::ThermalExpansion) || scene_.has(Effect::PlasticHeating) ||
                       scene_.has(Effect::PhaseChange) || (temperature_ >= 0 && anyTables_);
  // Scenes without couplings run the plain kernel: no temperature lookups in the particle loop.
  if (thermal) updateStressWith<true>();
  else updateStressWith<false>();
}

template <int D>
template <bool Thermal>
void Simulation<D>::updateStressWith() {
  const double* material = P_.data(P_.material);
  const double* mass = P_.data(P_.mass);
  const double* V0 = P_.data(P_.volume0);
  double* theta = temperature_ >= 0 ? P_.data(temperature_) : nullptr;
  const double* liquid = liquidFraction_ >= 0 ? P_.data(liquidFraction_) : nullptr;
  const bool expansion = scene_.has(Effect::ThermalExpansion), heating = scene_.has(Effect::PlasticHeating);
  const ConstitutiveFields f{mechanics_->F, mechanics_->stress, waveSpeed_, plasticStrain_, returnCase_};
  double cmax = 0, dissipated = 0;
  PlasticityReport report;
  // The parameters of particle p (at its temperature when couplings are on) and its thermal stretch.
  auto at = [&](std::size_t p, Material& m, double& stretch) {
    const Material& base = materials_[static_cast<int>(material[p])];
    stretch = 1;
    if constexpr (Thermal) {
      m = materialAt(base, theta[p], liquid ? liquid[p] : 0);
      if (expansion) stretch = thermalStretch(*base.spec, theta[p]);
    } else {
      m = base;
    }
  };
  if (returnCase_ >= 0) {
    auto t = timers_.scope(Stage::Plasticity);
    // Plastic heating: the elastic energy the projection removed becomes heat on the particle.
    auto heat = [&](std::size_t p, const Material& m, double removed) {
      if constexpr (Thermal) {
        if (heating) {
          const double q = m.spec->taylor_quinney.value_or(0) * V0[p] * removed;
          theta[p] += q / (mass[p] * m.spec->specific_heat);
          dissipated += q;
        }
      }
    };
    cmax = updatePlasticity<D>(materials_, P_, f, at, heat, report);
  }
  {
    auto t = timers_.scope(Stage::Stress);
    cmax = std::max(cmax, updateElasticStress<D>(materials_, P_, f, at));
  }
  maxWaveSpeed_ = cmax;
  double sums[4] = {static_cast<double>(report.elastic), static_cast<double>(report.tip),
                    static_cast<double>(report.projected), dissipated};
  double global[4];
  CALDERA_MPI(MPI_Allreduce(sums, global, 4, MPI_DOUBLE, MPI_SUM, comm_));
  int its = report.max_iterations;
  CALDERA_MPI(MPI_Allreduce(&its, &plasticityReport_.max_iterations, 1, MPI_INT, MPI_MAX, comm_));
  plasticityReport_.elastic = static_cast<Index>(global[0]);
  plasticityReport_.tip = static_cast<Index>(global[1]);
  plasticityReport_.projected = static_cast<Index>(global[2]);
  plasticHeat_ += global[3];
}

template <int D>
void Simulation<D>::changePhase() {
  auto t = timers_.scope(Stage::Couplings);
  double* theta = P_.data(temperature_);
  double* buffer = P_.data(latentHeat_);
  double* liquid = P_.data(liquidFraction_);
  const double* material = P_.data(P_.material);
  const double* mass = P_.data(P_.mass);
  for (std::size_t p = 0; p < P_.size(); ++p) {
    const MaterialSpec& m = *materials_[static_cast<int>(material[p])].spec;
    liquid[p] = exchangeLatentHeat(mass[p] * m.specific_heat, *m.melting_temperature, *m.latent_heat * mass[p],
                                   theta[p], buffer[p]);
  }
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
  writeCheckpoint<D>(comm_, path, P_, {time_, step_, lastDt_, frame_}, hashScene(scene_.text));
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
  P_ = std::move(c.particles);
  time_ = c.state.time;
  step_ = c.state.step;
  lastDt_ = c.state.dt;
  frame_ = c.state.frame;
  gridStale_ = true;
  partition_ = Partition::spaceFillingCurve(blockWeights(), size_);
  distribute();
  if (scene_.partitioner == "metis") rebalance();
  activateGrid();
  if (heat_) heat_ = std::make_unique<HeatConduction<D>>(comm_, scene_, P_, temperature_);
  if (mechanics_) {  // stress and wave speed are part of the state: nothing is recomputed
    const double* c = P_.data(waveSpeed_);
    maxWaveSpeed_ = P_.size() ? *std::max_element(c, c + P_.size()) : 0.0;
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
  if (step_ == 0) writeFrame(0);
  const int firstFrame = frame_ + 1;
  for (int frame = firstFrame; frame <= scene_.frames; ++frame) {
    const double target = frame * frameTime;
    const long firstStep = step_;
    const long heatIterationsBefore = heatIterations_;
    while (time_ < target - 1e-12 * frameTime) {
      // Take the rest of the frame when it is within 0.1 % of a stable step (no sliver steps).
      const double stable = stableTimeStep(), rest = target - time_;
      const double dt = rest <= 1.001 * stable ? rest : stable;
      if (dt < scene_.dt_min && target - time_ > scene_.dt_min)
        throw NumericalError("step " + std::to_string(step_) + ", t = " + std::to_string(time_) + ": dt = " +
                             std::to_string(dt) + " fell below time.dt_min");
      step(dt);
      lastDt_ = dt;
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
    os << std::setprecision(4) << "frame " << frame << "/" << scene_.frames << "  t " << time_ << "  dt " << lastDt_
       << "  steps " << step_ - firstStep << "  particles " << totals().particles;
    if (heat_) os << "  ksp its " << heatIterations_ - heatIterationsBefore;
    if (returnCase_ >= 0) os << "  projected " << plasticityReport_.projected;
    const int done = frame - firstFrame + 1;
    os << "  wall " << wall << " s  eta " << wall / done * (scene_.frames - frame) << " s\n";
    say(os.str());
  }
  say(summary());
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
       << (total > 0 ? 100 * worst[s] / total : 0) << "%\n";
  const double stepSeconds = total - worst[static_cast<int>(Stage::Output)];
  os << std::defaultfloat << std::setprecision(4) << "steps " << step_ << ", particle-steps " << totalPs
     << ", particle-steps/s " << (stepSeconds > 0 ? totalPs / stepSeconds : 0) << " (" << size_ << " rank(s))\n";
  if (writer_) os << "output: " << writer_->xdmfPath() << " (open in ParaView)\n";
  return os.str();
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace caldera
