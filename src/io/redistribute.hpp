// Rank-independent file layout: particles go to the rank that owns their id block and are sorted
// by id, so that each rank writes (or reads) one contiguous row range [r·N/P, (r+1)·N/P) of every
// dataset and a file written on 1 rank equals one written on P ranks.
//
// Cost, once per frame or checkpoint: one MPI_Alltoall of counts and one MPI_Alltoallv carrying
// every particle's fields (doublesPerParticle() · 8 bytes each) — a full all-to-all over the
// particles, which is why it runs only at output time and never in the time step. Transient memory
// per rank: the send buffer, the receive buffer and the result, i.e. about 3x the rank's particle
// storage. Local sort: O(n log n) on the ids.
#pragma once
#include "core/types.hpp"
#include "particles/particles.hpp"

#include <mpi.h>

namespace caldera {

// The id range rank `rank` of `size` owns: [total·rank/size, total·(rank+1)/size).
struct IdBlock {
  Index begin = 0, end = 0;
  Index size() const { return end - begin; }
};
IdBlock idBlock(Index total, int size, int rank);
// The rank whose IdBlock holds `id` (0 <= id < total).
int idOwner(Index id, Index total, int size);

// Sum of particles over comm.
template <int D>
Index globalCount(MPI_Comm comm, const Particles<D>& particles);

// A Particles with the same fields (names, components, kinds, units, order) and no particles.
template <int D>
Particles<D> emptyLike(const Particles<D>& particles);

// Collective. Returns a new Particles (the input is not modified) holding exactly the particles
// with ids in this rank's IdBlock, sorted by id. Throws std::runtime_error on every rank when the
// ids are not dense and unique (0..total-1) or the ranks disagree on the field list.
template <int D>
Particles<D> redistributeById(MPI_Comm comm, const Particles<D>& particles, Index total);

}  // namespace caldera
