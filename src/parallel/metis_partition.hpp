// Graph partitioning of the active blocks with METIS k-way. Vertices are blocks weighted by their
// particles (plus a small grid cost); edges join face-neighbour blocks, weighted by the halo a cut
// there would create. The new parts are relabelled to overlap the old owners as much as possible,
// so a repartition moves few particles.
#pragma once
#include "parallel/partition.hpp"

namespace caldera {

struct PartitionQuality {
  double imbalance = 1;    // max part weight / mean part weight
  double edge_cut = 0;     // total weight of cut edges (nodes of halo)
  Index blocks = 0;
};

// blocks: (key, particle count) of all active blocks, identical on every rank (Partition::gather).
// `previous` gives the old owners for the relabelling. Deterministic: computed on rank 0, broadcast.
template <int D>
Partition metisPartition(MPI_Comm comm, const std::vector<std::pair<BlockKey, double>>& blocks, int ranks,
                         const Partition& previous, int nodesPerBlockFace);

// Imbalance and edge cut of an assignment of the given blocks (for the report and the comparison
// of METIS with the space-filling curve).
template <int D>
PartitionQuality partitionQuality(const std::vector<std::pair<BlockKey, double>>& blocks, const Partition& partition,
                                  int ranks, int nodesPerBlockFace);

}  // namespace caldera
