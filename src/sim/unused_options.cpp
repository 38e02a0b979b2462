#include "sim/unused_options.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"

#include <string>

namespace caldera {

void refuseUnusedOptions(bool solved) {
  PetscInt n = 0;
  char **names = nullptr, **values = nullptr;
  CALDERA_PETSC(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::string unused;
  for (PetscInt k = 0; k < n; ++k) {
    const std::string name = names[k];  // without the leading '-'
    bool ours = name == "checkpoint";
    for (const char* prefix : {"heat_", "momentum_", "ksp_", "pc_", "mat_", "snes_"}) ours = ours || name.rfind(prefix, 0) == 0;
    const bool readBySolve = name.find("_view") != std::string::npos || name.find("_converged_r") != std::string::npos;
    if (ours && (solved || !readBySolve)) unused += (unused.empty() ? "-" : ", -") + name;
  }
  CALDERA_PETSC(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  if (!unused.empty())
    throw InputError("option(s) not used by this run: " + unused +
                     " (misspelt? the heat solver's options start with -heat_, the implicit momentum solver's with "
                     "-momentum_, and -help lists them; "
                     "-checkpoint is for caldera restart)");
}

}  // namespace caldera
