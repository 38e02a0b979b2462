// Graph partitioning of the active blocks with METIS k-way, on rank 0, for small rank counts (the
// block list is replicated on every rank; docs/scaling.md). Vertices are blocks weighted by
// blockCost; edges join face-neighbour blocks, weighted by the halo a cut there would create. The
// new parts are relabelled to overlap the old owners as much as possible, so a repartition moves
// few particles.
#pragma once
#include "parallel/partition.hpp"

namespace caldera {

// The owner of each of `blocks`: (key, particle count) of all active blocks, identical on every
// rank (Partition::gather). `previous` gives the old owners for the relabelling. Deterministic:
// computed on rank 0, broadcast. The result overrides a curve split (Partition::assign), which
// owns the blocks that become active later.
template <int D>
std::unordered_map<BlockKey, int> metisOwners(MPI_Comm comm, const std::vector<std::pair<BlockKey, double>>& blocks,
                                              const Partition& previous, int nodesPerBlockFace);

}  // namespace caldera
