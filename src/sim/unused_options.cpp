#include "sim/unused_options.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace caldera {
namespace {

// Options under Caldera's prefixes that PETSc reads inside a solve (reports, views).
bool readBySolveName(const std::string& name) {
  return name.find("_view") != std::string::npos || name.find("_converged_r") != std::string::npos;
}

// Which of `names` (without '-') a solve of `like` (its type and prefix) reads. A scratch solve
// (the identity, one row per rank) on a scratch options database that holds only these names,
// each with the value ascii:/dev/null: the real database is left as it is, nothing is printed or
// written, and the real solver is not touched. Collective.
std::set<std::string> readByScratchSolve(KSP like, const std::vector<std::string>& names) {
  struct Scratch {  // destroyed in this order whatever throws
    PetscOptions options = nullptr;
    ::Mat A = nullptr;
    ::Vec x = nullptr, b = nullptr;
    KSP ksp = nullptr;
    ~Scratch() {
      KSPDestroy(&ksp);
      VecDestroy(&x);
      VecDestroy(&b);
      MatDestroy(&A);
      PetscOptionsDestroy(&options);
    }
  } s;
  MPI_Comm comm = PetscObjectComm(reinterpret_cast<PetscObject>(like));
  const char* prefix = nullptr;
  KSPType type = nullptr;
  CALDERA_PETSC(KSPGetOptionsPrefix(like, &prefix));
  CALDERA_PETSC(KSPGetType(like, &type));
  CALDERA_PETSC(PetscOptionsCreate(&s.options));
  for (const std::string& name : names) CALDERA_PETSC(PetscOptionsSetValue(s.options, ("-" + name).c_str(), "ascii:/dev/null"));
  CALDERA_PETSC(MatCreate(comm, &s.A));
  CALDERA_PETSC(PetscObjectSetOptions(reinterpret_cast<PetscObject>(s.A), s.options));
  CALDERA_PETSC(MatSetSizes(s.A, 1, 1, PETSC_DECIDE, PETSC_DECIDE));
  CALDERA_PETSC(MatSetType(s.A, MATAIJ));
  CALDERA_PETSC(MatSetUp(s.A));
  PetscInt row, end;
  CALDERA_PETSC(MatGetOwnershipRange(s.A, &row, &end));
  CALDERA_PETSC(MatSetValue(s.A, row, row, 1.0, INSERT_VALUES));
  CALDERA_PETSC(MatAssemblyBegin(s.A, MAT_FINAL_ASSEMBLY));
  CALDERA_PETSC(MatAssemblyEnd(s.A, MAT_FINAL_ASSEMBLY));
  CALDERA_PETSC(MatCreateVecs(s.A, &s.x, &s.b));
  CALDERA_PETSC(VecSet(s.b, 1.0));
  CALDERA_PETSC(KSPCreate(comm, &s.ksp));
  CALDERA_PETSC(PetscObjectSetOptions(reinterpret_cast<PetscObject>(s.ksp), s.options));
  CALDERA_PETSC(KSPSetOptionsPrefix(s.ksp, prefix));
  CALDERA_PETSC(KSPSetType(s.ksp, type));
  PC pc;
  CALDERA_PETSC(KSPGetPC(s.ksp, &pc));
  CALDERA_PETSC(PetscObjectSetOptions(reinterpret_cast<PetscObject>(pc), s.options));
  CALDERA_PETSC(PCSetType(pc, PCNONE));
  CALDERA_PETSC(KSPSetOperators(s.ksp, s.A, s.A));
  CALDERA_PETSC(KSPSetFromOptions(s.ksp));
  CALDERA_PETSC(KSPSolve(s.ksp, s.b, s.x));
  std::set<std::string> read;
  for (const std::string& name : names) {
    PetscBool used = PETSC_FALSE;
    CALDERA_PETSC(PetscOptionsUsed(s.options, name.c_str(), &used));  // the name without its '-'
    if (used) read.insert(name);
  }
  return read;
}

}  // namespace

void refuseUnusedOptions(bool solved, KSP solver) {
  PetscInt n = 0;
  char **names = nullptr, **values = nullptr;
  CALDERA_PETSC(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::vector<std::string> ours, solveTime;
  for (PetscInt k = 0; k < n; ++k) {
    const std::string name = names[k];  // without the leading '-'
    bool mine = name == "checkpoint";
    for (const char* prefix : {"heat_", "momentum_", "ksp_", "pc_", "mat_", "snes_"}) mine = mine || name.rfind(prefix, 0) == 0;
    if (!mine) continue;
    ours.push_back(name);
    if (!solved && readBySolveName(name)) solveTime.push_back(name);
  }
  CALDERA_PETSC(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  // Before the first solve, the report options a solve would read are found by a scratch solve; a
  // run without a solver reads none of them.
  std::set<std::string> laterRead;
  if (!solveTime.empty() && solver) {
    try {
      laterRead = readByScratchSolve(solver, solveTime);
    } catch (const std::runtime_error&) {
      // A scratch value PETSc cannot take for one of them (a flag, not a viewer): they are left to
      // the check after the first solve, as before. (Every rank sees the same options and fails alike.)
      laterRead.insert(solveTime.begin(), solveTime.end());
    }
  }
  // The implicit momentum solver has no matrix before its first step, so the options its set-up
  // reads then (multigrid levels) and its report options are left to the check after its first
  // Krylov solve (docs/implicit.md).
  for (const std::string& name : ours)
    if (!solved && name.rfind("momentum_", 0) == 0) laterRead.insert(name);
  std::string unused;
  for (const std::string& name : ours)
    if (!laterRead.count(name)) unused += (unused.empty() ? "-" : ", -") + name;
  if (!unused.empty())
    throw InputError("option(s) not used by this run: " + unused +
                     " (misspelt? the heat solver's options start with -heat_, the implicit momentum solver's with "
                     "-momentum_, and -help lists them; "
                     "-checkpoint is for caldera restart)");
}

}  // namespace caldera
