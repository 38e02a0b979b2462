// The range of a KSP's convergence tolerances after KSPSetFromOptions: PETSc accepts any number
// from the options database, and a bad one runs to a wrong answer without a word.
#pragma once
#include <petscksp.h>

namespace caldera {

// Throws InputError naming the option (with the KSP's prefix) and its allowed values unless
// rtol is in (0, 1), atol >= 0 and finite, divtol >= 1 and max_it > 0.
void checkKspTolerances(KSP ksp);

}  // namespace caldera
