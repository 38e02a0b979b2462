// Stage timers: wall time per stage of the step, registered as PETSc log stages too. A stage that
// never runs shows zero. One fused into another's loop (the constitutive update in G2P) is timed
// inside that loop and its seconds move out of the enclosing stage (countWithin), so the summary's
// shares add up; -log_view, which only sees the pushed stages, counts it in the enclosing one.
#pragma once
#include "core/petsc_check.hpp"

#include <array>
#include <mpi.h>
#include <petsclog.h>

namespace caldera {

// Newton: the implicit momentum solve; Hessian and Preconditioner are timed inside it.
enum class Stage {
  Activate, P2G, Halo, Grid, Newton, Hessian, Preconditioner, Heat, G2P, Migration, Stress, Plasticity, Couplings,
  Output, Count
};

inline const char* stageName(Stage s) {
  static const char* names[] = {"activate", "P2G", "halo", "grid", "newton", "hessian", "precond", "heat", "G2P", "migration",
                                "stress", "plasticity", "couplings", "output"};
  return names[static_cast<int>(s)];
}

class StageTimers {
 public:
  StageTimers() {
    for (int s = 0; s < static_cast<int>(Stage::Count); ++s) {
      // PETSc keeps stages by name: registering twice (two Simulations in one process) reuses them.
      PetscLogStage id = -1;
      CALDERA_PETSC(PetscLogStageGetId(stageName(static_cast<Stage>(s)), &id));
      if (id < 0) CALDERA_PETSC(PetscLogStageRegister(stageName(static_cast<Stage>(s)), &id));
      ids_[s] = id;
    }
  }

  class Scope {
   public:
    Scope(StageTimers& t, Stage s) : t_(t), s_(static_cast<int>(s)), start_(MPI_Wtime()) {
      CALDERA_PETSC(PetscLogStagePush(t_.ids_[s_]));
    }
    ~Scope() {
      PetscLogStagePop();
      t_.seconds_[s_] += MPI_Wtime() - start_;
      t_.calls_[s_] += 1;
    }

   private:
    StageTimers& t_;
    int s_;
    double start_;
  };
  Scope scope(Stage s) { return Scope(*this, s); }
  // A stage that ran inside another's scope (the constitutive update inside G2P's loop), timed
  // there: its seconds move from the enclosing stage to it, so the shares still add up to 100 %.
  void countWithin(Stage s, Stage enclosing, double seconds) {
    calls_[static_cast<int>(s)] += 1;
    within_[static_cast<int>(s)] = static_cast<int>(enclosing);
    seconds_[static_cast<int>(s)] += seconds;
    seconds_[static_cast<int>(enclosing)] -= seconds;
  }
  // The stage whose time includes s (countWithin), or s itself.
  Stage timedIn(Stage s) const { return within_[static_cast<int>(s)] < 0 ? s : static_cast<Stage>(within_[static_cast<int>(s)]); }

  double seconds(Stage s) const { return seconds_[static_cast<int>(s)]; }
  long calls(Stage s) const { return calls_[static_cast<int>(s)]; }

 private:
  std::array<PetscLogStage, static_cast<int>(Stage::Count)> ids_{};
  std::array<double, static_cast<int>(Stage::Count)> seconds_{};
  std::array<long, static_cast<int>(Stage::Count)> calls_{};
  std::array<int, static_cast<int>(Stage::Count)> within_ = filled(-1);
  static std::array<int, static_cast<int>(Stage::Count)> filled(int v) {
    std::array<int, static_cast<int>(Stage::Count)> a;
    a.fill(v);
    return a;
  }
};

}  // namespace caldera
