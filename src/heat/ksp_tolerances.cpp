#include "heat/ksp_tolerances.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"

#include <cmath>
#include <sstream>

namespace caldera {

void checkKspTolerances(KSP ksp) {
  const char* prefix = nullptr;
  CALDERA_PETSC(KSPGetOptionsPrefix(ksp, &prefix));
  PetscReal rtol, atol, dtol;
  PetscInt maxit;
  CALDERA_PETSC(KSPGetTolerances(ksp, &rtol, &atol, &dtol, &maxit));
  // KSPSetFromOptions stores the values as given; out of range they run silently wrong (a
  // negative or NaN rtol stops at once, rtol >= 1 accepts the first guess) or crash (max_it < 0).
  const auto refuse = [&](const char* option, double value, const char* allowed) {
    std::ostringstream os;
    os << "PETSc option -" << (prefix ? prefix : "") << option << " " << value << ": must be " << allowed;
    throw InputError(os.str());
  };
  if (!(rtol > 0 && rtol < 1)) refuse("ksp_rtol", rtol, "in (0, 1)");
  if (!(atol >= 0 && std::isfinite(atol))) refuse("ksp_atol", atol, ">= 0 and finite");
  if (!(dtol >= 1)) refuse("ksp_divtol", dtol, ">= 1");
  if (!(maxit > 0)) refuse("ksp_max_it", static_cast<double>(maxit), "> 0");
}

}  // namespace caldera
