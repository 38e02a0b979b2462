// Rank and size of a communicator, for tests that run on several ranks.
#pragma once
#include <mpi.h>

namespace caldera::testing {

inline int rankOf(MPI_Comm comm) {
  int r;
  MPI_Comm_rank(comm, &r);
  return r;
}

inline int sizeOf(MPI_Comm comm) {
  int s;
  MPI_Comm_size(comm, &s);
  return s;
}

}  // namespace caldera::testing
