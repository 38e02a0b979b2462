// One owner for a PETSc object: destroys it with its class's XxxDestroy when the owner goes,
// including when the owner's constructor throws half-way (a KSP whose -heat_ options are refused
// must not leak). Converts to the raw object for PETSc calls; out() hands PETSc the address to
// create into (destroying what was held first).
#pragma once
#include "core/petsc_check.hpp"

#include <petscksp.h>
#include <petscsf.h>
#include <petscsnes.h>

#include <utility>

namespace caldera {

template <class T, PetscErrorCode (*Destroy)(T*)>
class PetscHandle {
 public:
  PetscHandle() = default;
  ~PetscHandle() {
    if (obj_) Destroy(&obj_);  // a destructor has no one to report a failure to
  }
  PetscHandle(const PetscHandle&) = delete;
  PetscHandle& operator=(const PetscHandle&) = delete;
  PetscHandle(PetscHandle&& o) noexcept : obj_(std::exchange(o.obj_, nullptr)) {}
  PetscHandle& operator=(PetscHandle&& o) noexcept {
    std::swap(obj_, o.obj_);
    return *this;
  }

  operator T() const { return obj_; }
  T get() const { return obj_; }
  // For XxxCreate(..., h.out()): what the handle held is destroyed (checked) first.
  T* out() {
    reset();
    return &obj_;
  }
  // Destroys the object now (checked); the handle is empty after.
  void reset() {
    if (obj_) CALDERA_PETSC(Destroy(&obj_));
  }

 private:
  T obj_ = nullptr;
};

using KspHandle = PetscHandle<KSP, KSPDestroy>;
using MatHandle = PetscHandle<::Mat, MatDestroy>;
using VecHandle = PetscHandle<::Vec, VecDestroy>;
using SnesHandle = PetscHandle<SNES, SNESDestroy>;
using SfHandle = PetscHandle<PetscSF, PetscSFDestroy>;
using IsHandle = PetscHandle<IS, ISDestroy>;

}  // namespace caldera
