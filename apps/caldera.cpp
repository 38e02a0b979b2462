// caldera: run, check or restart a scene.
//   caldera run scene.yaml [--overwrite] [PETSc options]
//                                               run it (e.g. -heat_pc_type gamg -log_view); refused
//                                               when the output folder holds an earlier run's frames,
//                                               unless --overwrite (which removes them first)
//   caldera restart scene.yaml [-checkpoint file] [PETSc options]
//                                               continue from a checkpoint, on any number of ranks
//   caldera check scene.yaml [PETSc options]    every rule of run (set-up, walls, options), the resolved
//                                               scene, the memory and a few steps' cost estimate
//   --max-memory SIZE (check, run, restart)     refuse scenes estimated above SIZE (24G, 512M, bytes)
//                                               instead of above the machine's memory
//   --progress SECONDS (run, restart)           a progress line inside a frame after this much wall
//                                               time (default 10; 0: only the frame lines)
//   caldera --help                              this text
//   caldera --version                           the version and the git commit of the build
// SIGTERM or SIGINT: the step finishes, a checkpoint is written, exit code 4.
// Exit codes: 0 ok, 1 failure, 2 bad input (nothing written), 3 numerical trouble, 4 stopped by a
// signal with its checkpoint written.
#include "core/collective.hpp"
#include "core/communicator.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "core/petsc_check.hpp"
#include "io/earlier_frames.hpp"
#include "io/output_lock.hpp"
#include "particles/start_warnings.hpp"
#include "core/stop_flag.hpp"
#include "core/strict_number.hpp"
#include "scene/scene.hpp"
#include "sim/memory_estimate.hpp"
#include "sim/simulation.hpp"
#include "sim/stop_request.hpp"
#include "version.hpp"

#include <petscsys.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

using namespace caldera;

namespace {

const char* kUsage =
    "usage: caldera run <scene.yaml> [--overwrite] [PETSc options]\n"
    "       caldera restart <scene.yaml> [-checkpoint <file>] [PETSc options]\n"
    "       caldera check <scene.yaml> [--overwrite] [PETSc options]\n"
    "       caldera --version\n"
    "       --max-memory <size> (check, run, restart): the memory limit for the scene's estimate (24G,\n"
    "       512M, bytes); default: the machine's memory\n"
    "       --progress <seconds> (run, restart): a progress line inside a long frame this often (default 10;\n"
    "       0: none)\n"
    "PETSc options of the heat solver take the prefix -heat_ (e.g. -heat_ksp_type cg -heat_pc_type gamg).\n"
    "A run into an output folder holding an earlier run's frames is refused; --overwrite removes\n"
    "that run's frames, particles.xdmf and checkpoint.h5 first.\n"
    "Exit codes: 0 ok, 1 failure, 2 bad input, 3 numerical trouble, 4 stopped by SIGTERM/SIGINT\n"
    "(checkpoint written; continue with caldera restart).\n";

// Particle count and memory from the fields the Simulation registers (no seeding, no allocation).
void printEstimate(const Scene& s, const MemoryEstimate& e) {
  const ParticleBudget b = particleBudget(s);
  const double bytes = 8.0 * b.words_per_particle;
  std::cout << "particles: " << b.particles << "\n"
            << "memory (estimate): " << bytes << " bytes per particle, " << std::setprecision(3)
            << b.particles * bytes / 1048576.0 << " MiB of particle state; the whole run about " << e.describe()
            << "\n";
}

// What run would do before its first frame, then a few steps to measure the cost (no output).
template <int D>
void checkScene(const Scene& scene, int rank) {
  Simulation<D> sim(PETSC_COMM_WORLD, scene);  // seeding and set-up: every rule run applies
  constexpr double kMeasureSeconds = 3;
  const RunEstimate e = sim.rehearse(kMeasureSeconds);
  if (rank != 0) return;
  int ranks = 1;
  CALDERA_MPI(MPI_Comm_size(PETSC_COMM_WORLD, &ranks));
  const double wall = e.wall();
  std::ostringstream os;
  os << std::setprecision(3) << "run estimate: the first step is " << e.first_dt << " s, so about " << e.steps
     << " steps to t = " << scene.end_time << " s; " << e.measured << " steps measured, " << e.seconds_per_step
     << " s each on " << ranks << " rank(s): about ";
  if (wall < 120) os << wall << " s";
  else if (wall < 7200) os << wall / 60 << " min";
  else os << wall / 3600 << " h";
  const bool explicitMechanics =
      scene.has(Effect::Mechanics) && scene.momentum_integrator == MomentumIntegration::Explicit;
  os << " of wall time, without output ("
     << (!scene.has(Effect::Mechanics) ? "heat alone steps at a fixed step"
         : explicitMechanics            ? "an estimate: the step follows the flow's speed and the elastic wave speed"
                                        : "an estimate: the step follows the flow's speed")
     << ")\n";
  std::cout << os.str();
}

template <int D>
int runScene(const Scene& scene, bool restart, bool overwrite, double progressSeconds) {
  std::optional<Simulation<D>> sim;  // a restart is built from its checkpoint: nothing is seeded
  if (restart) {
    char path[PETSC_MAX_PATH_LEN] = "";
    PetscBool given = PETSC_FALSE;
    CALDERA_PETSC(PetscOptionsGetString(nullptr, nullptr, "-checkpoint", path, sizeof path, &given));
    sim.emplace(PETSC_COMM_WORLD, scene, given ? std::string(path) : checkpointPath(scene));
  } else {
    sim.emplace(PETSC_COMM_WORLD, scene);  // set-up first: a scene refused here removes nothing
    // The lock before the earlier run's frames are looked at: a run that holds the folder is
    // named as such, and --overwrite never removes the frames of a run that is writing them.
    if (scene.write_output || scene.checkpoint_every_frames > 0)
      sim->holdOutputLock(std::make_unique<OutputLock>(PETSC_COMM_WORLD, scene.output_directory, std::cerr));
    if (scene.write_output) clearEarlierRun(PETSC_COMM_WORLD, scene.output_directory, scene.file, overwrite);
  }
  sim->setProgressInterval(progressSeconds);
  return sim->run(std::cout) ? kExitOk : kExitStopped;
}

}  // namespace

int main(int argc, char** argv) {
  // Before MPI_Init: Open MPI's shared-memory transport sizes a file of its own, and past the
  // file-size limit (ulimit -f) SIGXFSZ would kill the rank; ignored, every write that passes the
  // limit fails with EFBIG and is reported (exit 1).
  std::signal(SIGXFSZ, SIG_IGN);
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return kExitOk;
  }
  if (command == "--version") {
    std::cout << versionText() << "\n";
    return kExitOk;
  }
  if (command != "run" && command != "check" && command != "restart") {
    std::cerr << "caldera: " << (command.empty() ? "missing command" : "unknown command '" + command + "'")
              << " (allowed: run, restart, check)\n" << kUsage;
    return kExitBadInput;
  }
  // --overwrite is ours, wherever it stands; PETSc never sees it.
  bool overwrite = false;
  for (int k = 2; k < argc; ++k)
    if (!std::strcmp(argv[k], "--overwrite")) {
      overwrite = true;
      std::copy(argv + k + 1, argv + argc + 1, argv + k);  // with the terminating null
      --argc;
      --k;
    }
  if (overwrite && command == "restart") {
    std::cerr << "caldera restart: --overwrite is for run (a restart continues its own frames)\n" << kUsage;
    return kExitBadInput;
  }
  if (argc < 3) {
    std::cerr << "caldera " << command << ": missing scene file\n" << kUsage;
    return kExitBadInput;
  }
  const std::string path = argv[2];
  // --max-memory and --progress are Caldera's own: taken out before PETSc sees the options.
  std::string maxMemory, progress;
  for (int k = 3; k < argc; ++k) {
    const bool memory = !std::strcmp(argv[k], "--max-memory"), every = !std::strcmp(argv[k], "--progress");
    if (!memory && !every) continue;
    if (k + 1 >= argc) {
      std::cerr << "caldera: error: " << argv[k] << (memory ? " needs a size (such as 24G)\n" : " needs a number of seconds\n");
      return kExitBadInput;
    }
    (memory ? maxMemory : progress) = argv[k + 1];
    for (int j = k; j + 2 <= argc; ++j) argv[j] = argv[j + 2];
    argc -= 2;
    --k;
  }
  double progressSeconds = Simulation<2>::kProgressSeconds;
  if (!progress.empty()) {
    const auto seconds = strictNumber(progress);
    if (!seconds || !(*seconds >= 0)) {
      std::cerr << "caldera: error: --progress " << progress << ": must be a number of seconds >= 0 (0: no progress lines)\n";
      return kExitBadInput;
    }
    progressSeconds = *seconds;
  }
  // PETSc sees the arguments after the scene file (its options), plus PETSC_OPTIONS. Its errors
  // (a missing -options_file, a bad -heat_ value) reach the user as one line, not a traceback.
  argv[2] = argv[0];
  int petscArgc = argc - 2;
  char** petscArgv = argv + 2;
  const int initialised = MPI_Init(&argc, &argv);
  if (initialised != MPI_SUCCESS) {  // nothing to agree with: MPI is not there
    std::cerr << "caldera: error: MPI_Init failed (MPI error " << initialised << ")\n";
    return kExitFailure;
  }
  // MPI_COMM_WORLD returns its errors too, as a Simulation's communicator does: a failing call in
  // main, in PETSc on PETSC_COMM_WORLD or in refuseIfTooLarge becomes an exception with MPI's
  // message and exit code 1, agreed below, instead of MPI's default handler ending the job with an
  // MPI error class for its exit code. If even this fails, only the default handler is left.
  if (MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN) != MPI_SUCCESS) {
    std::cerr << "caldera: error: MPI_Comm_set_errhandler on MPI_COMM_WORLD failed\n";
    MPI_Abort(MPI_COMM_WORLD, kExitFailure);
  }
  int rank = 0;
  std::optional<Communicator> exitComm;  // the exit code's agreement and nothing else
  try {
    CALDERA_MPI(MPI_Comm_rank(MPI_COMM_WORLD, &rank));
    exitComm.emplace(MPI_COMM_WORLD);
  } catch (const std::exception& e) {
    std::cerr << "caldera: [rank " << rank << "] " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, kExitFailure);
  }
  // This rank's outcome: its exit code, the line it prints ("caldera: " kind what, with "[rank r] "
  // before the kind when it is named), and whether every rank shares it (then the exit agreement
  // waits for every rank; otherwise some may be blocked where this one left).
  int code = kExitOk;
  std::string kind, what;
  bool everyRank = true, named = false;  // named: an unexpected failure always says which rank
  const auto failed = [&](int c, const std::string& k, const std::string& w, bool all, bool n = false) {
    code = c;
    kind = k;
    what = w;
    everyRank = all;
    named = n;
  };
  bool petsc = false;  // PETSc initialised: finalised before MPI
  try {
    // PETSc reads an -options_file on rank 0 alone and fails there, leaving the other ranks waiting
    // for it: a missing one is caught here, on every rank alike.
    std::string missing;
    for (int k = 1; rank == 0 && k + 1 < petscArgc; ++k)
      if (!std::strcmp(petscArgv[k], "-options_file") && !std::ifstream(petscArgv[k + 1])) missing = petscArgv[k + 1];
    int bad = missing.empty() ? 0 : 1;
    CALDERA_MPI(MPI_Bcast(&bad, 1, MPI_INT, 0, MPI_COMM_WORLD));
    if (bad) throw Agreed<InputError>("-options_file " + missing + ": cannot open it");
    CALDERA_PETSC(PetscPushErrorHandler(quietPetscErrors, nullptr));
    // PETSc's signal handler would turn SIGTERM into MPI_Abort, and PetscFinalize resets SIGTERM to
    // its default: a second stop signal while rank 0 renames the stop checkpoint would then kill a
    // rank (exit 143, no checkpoint). Caldera handles SIGTERM and SIGINT itself (sim/stop_request).
    CALDERA_PETSC(PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr));
    if (PetscInitialize(&petscArgc, &petscArgv, nullptr, nullptr)) throw InputError("PETSc options: " + lastPetscError());
    petsc = true;
    if (command != "check") installStopHandlers();  // also honoured while seeding (exit 4, nothing written)
    // Every rank validates (a file one rank cannot read is every rank's error); nothing is written on error.
    std::optional<Scene> loaded;
    std::optional<MemoryEstimate> estimated;
    agreeOnFailure(PETSC_COMM_WORLD, [&] {
      activeIsa();  // a CALDERA_ISA this CPU cannot run is an input error before anything starts
      loaded = loadScene(path);
      // Before anything is seeded or allocated (a scene of 1e11 particles would hang the set-up).
      estimated = estimateMemory(*loaded);
    });
    const Scene& scene = *loaded;
    const MemoryEstimate& estimate = *estimated;
    refuseIfTooLarge(PETSC_COMM_WORLD, scene, estimate, maxMemory.empty() ? 0 : parseMemorySize("--max-memory", maxMemory));
    // Pitfalls of the initial state that are not errors. Every rank looks (as every rank seeds), so
    // that a file that fails to read fails everywhere; rank 0 prints.
    if (command != "restart") {
      std::vector<std::string> warnings;
      agreeOnFailure(PETSC_COMM_WORLD, [&] { warnings = startWarnings(scene); });
      for (const std::string& w : warnings)
        if (rank == 0) std::cerr << "caldera: warning: " << w << "\n";
    }
    if (command == "check") {
      // The rule run applies to the output folder, without removing anything.
      const std::size_t earlier =
          scene.write_output ? clearEarlierRun(PETSC_COMM_WORLD, scene.output_directory, scene.file, overwrite, false) : 0;
      if (rank == 0) {
        std::cout << describe(scene);
        printEstimate(scene, estimate);
        std::cout << "vector kernels: " << isaName(activeIsa()) << " (this CPU runs " << isaName(hostIsa()) << ")\n";
        if (earlier > 0)
          std::cout << "output: run --overwrite will first remove " << earlier << " file(s) of an earlier run in "
                    << scene.output_directory << "\n";
        std::cout << std::flush;
      }
      if (scene.dimension == 2) checkScene<2>(scene, rank);
      else checkScene<3>(scene, rank);
    } else {
      const bool restart = command == "restart";
      code = scene.dimension == 2 ? runScene<2>(scene, restart, overwrite, progressSeconds)
                                   : runScene<3>(scene, restart, overwrite, progressSeconds);
    }
  } catch (const InputError& e) {
    failed(kExitBadInput, "error: ", e.what(), everyRankThrew(e));
  } catch (const StoppedDuringSetup& e) {
    failed(kExitStopped, "", e.what(), true);  // every rank stops there (seedBodies agrees)
  } catch (const NumericalError& e) {
    failed(kExitNumerical, "numerical failure: ", e.what(), everyRankThrew(e));
  } catch (const std::exception& e) {
    failed(kExitFailure, "", e.what(), everyRankThrew(e), true);
  }
  // Rank 0's console is the run's report: output that could not be written is a failure (a full
  // disk under `caldera check > file`), this rank's alone.
  if (!(std::cout << std::flush) && exitGravity(kExitFailure) > exitGravity(code))
    failed(kExitFailure, "error: ", "cannot write to the standard output", false);
  // One exit code on every rank; the lowest rank with it prints its line (to the standard output
  // for a stop), and a rank whose own message differs prints its own too.
  const auto print = [&](bool tagged) {
    std::ostream& to = code == kExitStopped ? std::cout : std::cerr;
    to << "caldera: " << (tagged || named ? "[rank " + std::to_string(rank) + "] " : "") << kind << what << "\n"
       << std::flush;
  };
  constexpr double kGraceSeconds = 15;  // for ranks that throw at once in step, unwinding included
  int exitCode = code;
  try {
    const ExitAgreement a = agreeOnExit(*exitComm, code, what, everyRank, kGraceSeconds, [&] { print(true); });
    // (An agreed error is the same on every rank: the source alone prints it.)
    if (code != kExitOk && (rank == a.source || (!everyRank && what != a.message))) print(rank != a.source);
    exitCode = a.code;
  } catch (const std::exception& e) {
    std::cerr << "caldera: [rank " << rank << "] exit agreement: " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, exitGravity(code) > exitGravity(kExitFailure) ? code : kExitFailure);
  }
  // Every rank is here, in step: PETSc's and MPI's finalisation are collective.
  int finalised = 0;
  if (petsc && PetscFinalize()) {
    std::cerr << "caldera: [rank " << rank << "] PetscFinalize failed: " << lastPetscError() << "\n";
    finalised = 1;
  }
  if (MPI_Allreduce(MPI_IN_PLACE, &finalised, 1, MPI_INT, MPI_MAX, *exitComm) != MPI_SUCCESS) finalised = 1;
  if (finalised && exitCode == kExitOk) exitCode = kExitFailure;
  exitComm.reset();
  // After MPI_Finalize nothing can be agreed: a rank whose finalisation fails says so and exits 1.
  if (MPI_Finalize() != MPI_SUCCESS) {
    std::cerr << "caldera: [rank " << rank << "] MPI_Finalize failed\n";
    return exitCode == kExitOk ? kExitFailure : exitCode;
  }
  return exitCode;
}
