// Caldera's own communicator: a duplicate of the caller's, so that the fixed message tags of the
// halo and the migration cannot meet a host program's messages, with MPI_ERRORS_RETURN, so that a
// failing MPI call returns its code to CALDERA_MPI (an exception with MPI's message) instead of
// aborting every rank. PETSc objects made on it duplicate it again internally, inheriting both.
#pragma once
#include "core/petsc_check.hpp"

#include <mpi.h>

#include <utility>

namespace caldera {

class Communicator {
 public:
  explicit Communicator(MPI_Comm parent) {
    CALDERA_MPI(MPI_Comm_dup(parent, &comm_));
    // Set before any use: a call failing on the duplicate must reach our checks, not abort.
    CALDERA_MPI(MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN));
  }
  ~Communicator() {
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);  // a destructor: nothing to report to
  }
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;
  Communicator(Communicator&& o) noexcept : comm_(std::exchange(o.comm_, MPI_COMM_NULL)) {}
  Communicator& operator=(Communicator&& o) noexcept {
    std::swap(comm_, o.comm_);
    return *this;
  }

  MPI_Comm get() const { return comm_; }
  operator MPI_Comm() const { return comm_; }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
};

}  // namespace caldera
