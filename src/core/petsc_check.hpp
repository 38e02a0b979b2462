// PETSc calls outside functions that return PetscErrorCode: a failure becomes an exception.
#pragma once
#include <petscsys.h>
#include <stdexcept>
#include <string>

#define CALDERA_PETSC(call)                                                                 \
  do {                                                                                      \
    PetscErrorCode caldera_ierr_ = (call);                                                  \
    if (caldera_ierr_) {                                                                    \
      const char* caldera_text_ = nullptr;                                                  \
      PetscErrorMessage(caldera_ierr_, &caldera_text_, nullptr);                            \
      throw std::runtime_error(std::string("PETSc error in ") + #call + " at " + __FILE__ + \
                               ":" + std::to_string(__LINE__) + ": " +                      \
                               (caldera_text_ ? caldera_text_ : "unknown"));                \
    }                                                                                       \
  } while (0)

#define CALDERA_MPI(call)                                                                  \
  do {                                                                                     \
    int caldera_mpierr_ = (call);                                                          \
    if (caldera_mpierr_ != MPI_SUCCESS)                                                    \
      throw std::runtime_error(std::string("MPI error in ") + #call + " at " + __FILE__ + \
                               ":" + std::to_string(__LINE__));                            \
  } while (0)
