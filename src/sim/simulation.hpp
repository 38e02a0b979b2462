// The Simulation sequences the time step from the scene's effects (docs/architecture.md, "One time step").
// It owns the particles, the partition and the grid; every kernel lives in its own concern's folder.
// An effect the scene does not list has no fields, no loop work and no PETSc objects here.
#pragma once
#include "grid/block_grid.hpp"
#include "heat/heat_conduction.hpp"
#include "scene/scene.hpp"
#include "particles/particles.hpp"
#include "material/constitutive_update.hpp"
#include "material/materials.hpp"
#include "sim/stages.hpp"
#include "transfer/momentum_transfer.hpp"

#include <iosfwd>
#include <memory>
#include <optional>

namespace caldera {

template <int D> class FrameWriter;

// Global sums over all ranks (collective to compute).
struct Totals {
  Index particles = 0;
  double mass = 0;
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum = Eigen::Vector3d::Zero();  // about the origin; 2D: z only
  double kinetic = 0, potential = 0, elastic = 0;
  double thermal = 0;  // sum m c theta plus the latent heat held in phase buffers
  double latent = 0;   // the latent heat alone
  double total_energy() const { return kinetic + potential + elastic + thermal; }
};


// What a repartition did (global values).
struct RebalanceReport {
  double imbalance_before = 1, imbalance_after = 1;  // max/mean particle weight at block granularity
  double measured_imbalance = 1;                     // max/mean measured step cost that triggered it
  double edge_cut = 0;                               // halo nodes cut by the new partition
  Index moved = 0;                                   // particles that changed rank
  double seconds = 0;                                // partition + migration
};

template <int D>
class Simulation {
 public:
  Simulation(MPI_Comm comm, const Scene& scene);
  ~Simulation();

  // The largest stable dt (CFL with the current wave speed), capped by dt_max. Collective.
  double stableTimeStep() const;
  // One time step of size dt. Collective.
  void step(double dt);
  // Runs to the scene's end time: a frame every end/frames, output, one progress line per frame on
  // rank 0, and a summary at the end. Checkpoints every scene.checkpoint_every_frames frames, and
  // when SIGTERM/SIGINT asks the run to stop (then it returns false). Collective.
  bool run(std::ostream& progress);

  // The complete state (every particle field, time, step, dt, frame, the scene's hash), in a file
  // whose layout does not depend on the rank count, written atomically. Collective.
  void checkpoint(const std::string& path) const;
  // Continues from a checkpoint written by any rank count for the same scene. Collective.
  void restore(const std::string& path);
  std::string checkpointPath() const { return scene_.output_directory + "/checkpoint.h5"; }

  // Repartitions the active blocks with the scene's partitioner and migrates the particles. Collective.
  RebalanceReport rebalance();
  const RebalanceReport& lastRebalance() const { return lastRebalance_; }
  int rebalances() const { return rebalances_; }

  Totals totals() const;
  double time() const { return time_; }
  long steps() const { return step_; }
  Particles<D>& particles() { return P_; }
  const Particles<D>& particles() const { return P_; }
  const StageTimers& timers() const { return timers_; }
  const Scene& scene() const { return scene_; }
  const BlockGrid<D>& grid() const { return grid_; }
  const PlasticityReport& plasticity() const { return plasticityReport_; }  // last step, global counts
  const HeatStepReport& heatReport() const { return heatReport_; }
  // Heat added by plastic heating so far (J, all ranks).
  double plasticHeat() const { return plasticHeat_; }
  bool hasHeat() const { return static_cast<bool>(heat_); }
  std::size_t particlesMigrated() const { return migrated_; }
  // Particles that reached the domain edge and were held back (local count).
  std::size_t particlesEscaped() const { return escaped_; }
  // Grid rebuilds (activation + sort) so far. The grid is rebuilt only when a particle changed its
  // base block or the +1 neighbours its stencil reaches, or particles changed rank; otherwise the
  // rebuild would give the same grid and order. rebuildGridEveryStep(true) turns the reuse off
  // (the test that reuse is exact compares the two).
  long gridRebuilds() const { return gridRebuilds_; }
  void rebuildGridEveryStep(bool always) { alwaysRebuild_ = always; }
  // The stage summary table (rank 0 prints it).
  std::string summary() const;

 private:
  int kernelWidth() const { return static_cast<int>(scene_.kernel) + 1; }
  int ownerOf(const Vec<D>& x) const;
  void distribute();          // migrate every particle to the owner of its base block
  std::vector<std::pair<BlockKey, double>> blockWeights() const;  // all ranks' blocks with particle counts
  void maybeRebalance();      // repartition when the measured step cost is too uneven
  void activateGrid();
  bool gridCurrent() const;  // would activateGrid() rebuild the same grid? Collective.
  void sortParticles();
  void updateStress();        // elastic stress, or return mapping for sand; the wave speed
  template <bool Thermal> void updateStressWith();
  void changePhase();         // latent heat between temperature and the phase buffer
  void writeFrame(int frame);

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  Scene scene_;
  std::vector<Material> materials_;
  BlockLattice<D> lattice_;
  Partition partition_;
  BlockGrid<D> grid_;
  Particles<D> P_;
  Vec<D> gravity_ = Vec<D>::Zero();
  StageTimers timers_;

  // mechanics (present only with the mechanics effect)
  std::optional<MomentumFields<D>> mechanics_;
  std::vector<double> momentum_;  // grid [m, mv] per node
  FieldId plasticStrain_ = -1, returnCase_ = -1;
  FieldId waveSpeed_ = -1;   // per particle, from the current state (sets dt)
  double maxWaveSpeed_ = 0;  // local, from the last stress update
  PlasticityReport plasticityReport_;

  // heat (present only with the heat effect)
  FieldId temperature_ = -1;
  FieldId latentHeat_ = -1, liquidFraction_ = -1;  // phase change
  bool anyTables_ = false;                         // temperature-dependent parameters
  double plasticHeat_ = 0;                         // J added by plastic heating (global, cumulative)
  std::unique_ptr<HeatConduction<D>> heat_;
  HeatStepReport heatReport_;
  long heatIterations_ = 0;

  std::unique_ptr<FrameWriter<D>> writer_;
  double time_ = 0;
  long step_ = 0;
  int frame_ = 0;         // last completed frame
  double lastDt_ = 0;
  std::size_t migrated_ = 0, escaped_ = 0;
  // Grid reuse: each particle's reach bits at the last rebuild (its block is grid_.particleBlock()),
  // and whether particles or the partition changed since.
  std::vector<unsigned char> reach_;
  bool gridStale_ = true, alwaysRebuild_ = false;
  long gridRebuilds_ = 0;
  RebalanceReport lastRebalance_;
  int rebalances_ = 0;
  double costAtLastCheck_ = 0;
  long particleSteps_ = 0;  // local particles summed over steps
};

}  // namespace caldera
