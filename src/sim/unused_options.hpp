// Options that Caldera owns and that nothing read: a misspelt -heat_ksp_tpye must not run silently
// with the default solver.
#pragma once
#include <petscksp.h>

namespace caldera {

// Collective over PETSC_COMM_WORLD's options (every rank holds the same database). Throws an
// InputError naming each unused option under Caldera's prefixes: its solvers' -heat_, the
// unprefixed -ksp_, -pc_ and -mat_ (Caldera creates no unprefixed solver, so these are a forgotten
// -heat_) and its own -checkpoint. Other unused options are left alone: PETSc reads some global
// options (-log_view, -malloc_dump, ...) only at PetscFinalize.
// PETSc reads a solver's report options (-heat_ksp_converged_reason, -heat_ksp_view_solution, any
// name with "_view" or "_converged_r") inside each solve. Before the first solve (solved = false)
// a scratch solve of `solver`'s type and prefix, on a scratch copy of those options that prints
// nothing, tells which of them a solve reads; the rest are refused with the others (without a
// solver, all are). Simulation::run calls this at the end of set-up, before anything is written,
// and again after the first solve (solved = true: every option must have been read by then).
void refuseUnusedOptions(bool solved, KSP solver = nullptr);

}  // namespace caldera
