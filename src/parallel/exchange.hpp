// Sparse data exchange: each rank sends a vector to a few ranks that do not know they will
// receive it. PETSc's PetscCommBuildTwoSided discovers the senders, then one message per
// neighbour rank carries the data. Discovery uses the non-blocking-barrier algorithm: messages go
// only to the ranks that get data (PETSc's default reduces a P-sized array on every rank).
#pragma once
#include "core/petsc_check.hpp"

#include <map>
#include <mpi.h>
#include <vector>

namespace caldera {

template <class T> MPI_Datatype mpiType();
template <> inline MPI_Datatype mpiType<double>() { return MPI_DOUBLE; }
template <> inline MPI_Datatype mpiType<long long>() { return MPI_LONG_LONG; }
template <> inline MPI_Datatype mpiType<long>() { return MPI_LONG; }
template <> inline MPI_Datatype mpiType<int>() { return MPI_INT; }
template <> inline MPI_Datatype mpiType<std::uint64_t>() { return MPI_UINT64_T; }

// outgoing[rank] is sent to rank (empty vectors are not sent); returns incoming[rank].
template <class T>
std::map<int, std::vector<T>> sparseExchange(MPI_Comm comm, const std::map<int, std::vector<T>>& outgoing,
                                             int tag = 7001) {
  std::vector<PetscMPIInt> to, counts;
  for (const auto& [rank, data] : outgoing)
    if (!data.empty()) {
      to.push_back(rank);
      counts.push_back(static_cast<PetscMPIInt>(data.size()));
    }
  CALDERA_PETSC(PetscCommBuildTwoSidedSetType(comm, PETSC_BUILDTWOSIDED_IBARRIER));  // PetscSF set-up too
  PetscMPIInt nfrom = 0, *from = nullptr;
  PetscMPIInt* fromCounts = nullptr;
  CALDERA_PETSC(PetscCommBuildTwoSided(comm, 1, MPI_INT, static_cast<PetscMPIInt>(to.size()), to.data(),
                                       counts.data(), &nfrom, &from, &fromCounts));
  std::map<int, std::vector<T>> incoming;
  std::vector<MPI_Request> requests;
  requests.reserve(nfrom + to.size());
  for (PetscMPIInt k = 0; k < nfrom; ++k) {
    auto& buffer = incoming[from[k]];
    buffer.resize(fromCounts[k]);
    requests.emplace_back();
    CALDERA_MPI(MPI_Irecv(buffer.data(), fromCounts[k], mpiType<T>(), from[k], tag, comm, &requests.back()));
  }
  for (std::size_t k = 0; k < to.size(); ++k) {
    requests.emplace_back();
    CALDERA_MPI(MPI_Isend(outgoing.at(to[k]).data(), counts[k], mpiType<T>(), to[k], tag, comm,
                          &requests.back()));
  }
  CALDERA_MPI(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE));
  CALDERA_PETSC(PetscFree(from));
  CALDERA_PETSC(PetscFree(fromCounts));
  return incoming;
}

}  // namespace caldera
