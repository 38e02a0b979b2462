// Heat-only benchmark: a 3D block of about N particles (8 per cell, quadratic or linear heat
// kernel), one geometry/assembly, a step on the same grid, a step that rebuilds the geometry as a
// moving body does (same blocks: the matrix's pattern is reused), at a small and a large dt with
// Jacobi, GAMG and hypre BoomerAMG (the options files in configs/petsc), and the matrix-free
// operator against the assembled one.
//   bench_heat [-n particles (1e6)] [-solvers jacobi,gamg,hypre] [-kernel 1|2 (2)]
// Prints a Markdown table for docs/heat.md.
#include "../../tests/support/heat_testing.hpp"
#include "core/error.hpp"

#include <chrono>
#include <cstdio>
#include <sstream>

namespace caldera {
using namespace heat_testing;
namespace {

// configs/petsc beside this source file (the benchmark is run from a build tree).
std::string configDir() {
  std::string f = __FILE__;
  return f.substr(0, f.rfind("apps/bench/")) + "configs/petsc";
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Result {
  HeatStepReport first, second, moved;
  double mult = 0;  // seconds per MatMult
  double nnz = 0;
  int rows = 0;
};

Result run(MPI_Comm comm, long target, int kernel, const std::string& opts, HeatOperator op, double dtFactor) {
  const int side = static_cast<int>(std::lround(std::cbrt(target / 8.0)));  // cells per edge
  const double dx = 1.0 / 64;
  const double L = side * dx;
  Scene s = scene(3, Vector(3, 0.0), Vector(3, L + 8 * dx), dx, kernel, {{2000, 800, 3.0}});
  s.heat.operator_type = op;
  if (!opts.empty()) {
    const std::string path = configDir() + "/heat-" + opts + ".opts";
    CALDERA_PETSC(PetscOptionsInsertFile(comm, nullptr, path.c_str(), PETSC_TRUE));
  }
  HeatRun<3> r(comm, s);
  addBox<3>(comm, r.body, s, Vec<3>::Constant(2 * dx), Vec<3>::Constant(2 * dx + L), 2,
            [](const Vec<3>&) { return 0; },
            [&](const Vec<3>& x) { return 300 + 50 * std::sin(9 * x[0] / L) * std::cos(7 * x[1] / L) + 20 * x[2] / L; });
  r.start();
  if (!opts.empty()) CALDERA_PETSC(PetscOptionsClear(nullptr));
  const double explicitLimit = 2000 * 800 * dx * dx / (6 * 3.0);
  const double dt = dtFactor * explicitLimit;
  Result res;
  res.first = r.step(dt, 0, true);
  res.second = r.step(dt, 1, false);
  res.moved = r.step(dt, 2, true);
  // MatMult timing on the operator the solver used.
  ::Mat A;
  CALDERA_PETSC(KSPGetOperators(r.heat->solver(), &A, nullptr));
  ::Vec x, y;
  CALDERA_PETSC(MatCreateVecs(A, &x, &y));
  CALDERA_PETSC(VecSet(x, 1.0));
  CALDERA_PETSC(MatMult(A, x, y));
  const int reps = 10;
  CALDERA_MPI(MPI_Barrier(comm));
  const double t0 = now();
  for (int k = 0; k < reps; ++k) CALDERA_PETSC(MatMult(A, x, y));
  CALDERA_MPI(MPI_Barrier(comm));
  res.mult = (now() - t0) / reps;
  PetscInt rows;
  CALDERA_PETSC(MatGetSize(A, &rows, nullptr));
  res.rows = rows;
  if (op == HeatOperator::Assembled) {
    MatInfo info;
    CALDERA_PETSC(MatGetInfo(A, MAT_GLOBAL_SUM, &info));
    res.nnz = info.nz_used;
  }
  CALDERA_PETSC(VecDestroy(&x));
  CALDERA_PETSC(VecDestroy(&y));
  return res;
}

}  // namespace
}  // namespace caldera

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  using namespace caldera;
  try {
    PetscReal n = 1e6;
    char solvers[256] = "jacobi,gamg,hypre";
    PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-n", &n, nullptr));
    PetscCall(PetscOptionsGetString(nullptr, nullptr, "-solvers", solvers, sizeof solvers, nullptr));
    PetscInt kernel = 2;
    PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-kernel", &kernel, nullptr));
    if (kernel != 1 && kernel != 2) throw InputError("bench_heat: -kernel must be 1 (linear) or 2 (quadratic)");
    MPI_Comm comm = PETSC_COMM_WORLD;
    int rank, ranks;
    CALDERA_MPI(MPI_Comm_rank(comm, &rank));
    CALDERA_MPI(MPI_Comm_size(comm, &ranks));
    if (rank == 0)
      std::printf("heat benchmark: ~%.3g particles, %d rank(s), heat kernel order %d\n\n"
                  "| operator | PC | dt / explicit limit | unknowns | assembly s | KSP setup s | solve s | its | "
                  "reuse step: setup s | solve s | its | moved step: assembly s | MatMult ms | MatMult GB/s |\n"
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                  double(n), ranks, static_cast<int>(kernel));
    std::stringstream list(solvers);
    std::vector<std::string> pcs;
    for (std::string item; std::getline(list, item, ',');) pcs.push_back(item);
    for (double factor : {10.0, 1e4}) {
      for (const auto& pc : pcs) {
        const Result r = run(comm, static_cast<long>(n), static_cast<int>(kernel), pc, HeatOperator::Assembled, factor);
        // CSR MatMult traffic: 12 bytes per nonzero (value + column) + 8 per row in, 8 out, 4 row ptr.
        const double bytes = r.nnz * 12 + r.rows * (8 + 8 + 8 + 4);
        if (rank == 0)
          std::printf("| assembled | %s | %g | %d | %.3f | %.3f | %.3f | %d | %.3f | %.3f | %d | %.3f | %.2f | %.1f |\n",
                      pc.c_str(), factor, r.first.unknowns, r.first.assemble_seconds, r.first.setup_seconds,
                      r.first.solve_seconds, r.first.iterations, r.second.setup_seconds, r.second.solve_seconds,
                      r.second.iterations, r.moved.assemble_seconds, 1e3 * r.mult, bytes / r.mult / 1e9);
      }
      const Result r = run(comm, static_cast<long>(n), static_cast<int>(kernel), "jacobi", HeatOperator::MatrixFree, factor);
      if (rank == 0)
        std::printf("| matrix-free | jacobi | %g | %d | %.3f | %.3f | %.3f | %d | %.3f | %.3f | %d | %.3f | %.2f | - |\n",
                    factor, r.first.unknowns, r.first.assemble_seconds, r.first.setup_seconds, r.first.solve_seconds,
                    r.first.iterations, r.second.setup_seconds, r.second.solve_seconds, r.second.iterations,
                    r.moved.assemble_seconds, 1e3 * r.mult);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_heat: %s\n", e.what());
    PetscCall(PetscFinalize());
    return 1;
  }
  PetscCall(PetscFinalize());
  return 0;
}
