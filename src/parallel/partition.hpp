// Which rank owns which block. Every rank holds the same Partition, so the owner of any block is
// known without communication: a space-filling-curve split (P-1 cuts on the Morton key) covers
// every block, and an explicit assignment (from METIS, for small rank counts) may override it for
// the blocks active when the partition was made. A particle is owned by the owner of the block
// holding its base node.
#pragma once
#include "core/block_lattice.hpp"

#include <algorithm>
#include <mpi.h>
#include <unordered_map>
#include <utility>
#include <vector>

namespace caldera {

// The cost model the partition balances and the rebalance check measures: a block weighs its
// particles plus about one particle's work for its grid, even when empty. Particle counts make
// every decision deterministic (wall-clock costs would make two identical runs differ).
constexpr double kBlockGridCost = 1;
inline double blockCost(double particles) { return particles + kBlockGridCost; }

class Partition {
 public:
  Partition() = default;
  explicit Partition(int ranks) : cuts_(ranks > 0 ? ranks - 1 : 0, ~BlockKey(0)) {}
  // A partition as it was (a checkpoint's): cuts ascending, one fewer than the ranks.
  Partition(std::vector<BlockKey> cuts, std::unordered_map<BlockKey, int> explicitOwners)
      : cuts_(std::move(cuts)), assigned_(std::move(explicitOwners)) {}

  int owner(BlockKey k) const {
    if (!assigned_.empty()) {
      auto it = assigned_.find(k);
      if (it != assigned_.end()) return it->second;
    }
    return static_cast<int>(std::upper_bound(cuts_.begin(), cuts_.end(), k) - cuts_.begin());
  }

  // Splits the curve into parts of equal blockCost over the ranks of comm. local: (key, particle
  // count) of the blocks this rank holds particles in; a block may appear on several ranks (its
  // counts add up). Distributed: a bisection on the key of every cut at once, one Allreduce of
  // P-1 weights per halving of the key range (~log2 of the active key span). No block list is
  // gathered; the result depends only on the global counts, not on where they are. Collective.
  static Partition spaceFillingCurve(MPI_Comm comm, std::vector<std::pair<BlockKey, double>> local);
  // Gathers the local (key, count) lists of all ranks on every rank (sorted by key, duplicates
  // summed): the replicated input of METIS, which stays for small rank counts. Collective.
  static std::vector<std::pair<BlockKey, double>> gather(MPI_Comm comm,
                                                        const std::vector<std::pair<BlockKey, double>>& local);

  void assign(std::unordered_map<BlockKey, int> explicitOwners) { assigned_ = std::move(explicitOwners); }
  const std::vector<BlockKey>& cuts() const { return cuts_; }
  const std::unordered_map<BlockKey, int>& assigned() const { return assigned_; }
  // Bytes this rank holds for the partition (cuts and explicit owners; the scaling report).
  std::size_t bytes() const {
    return cuts_.size() * sizeof(BlockKey) + assigned_.size() * (sizeof(BlockKey) + sizeof(int) + 2 * sizeof(void*));
  }

 private:
  std::vector<BlockKey> cuts_;  // rank r owns keys in [cuts[r-1], cuts[r])
  std::unordered_map<BlockKey, int> assigned_;
};

struct PartitionQuality {
  double imbalance = 1;  // max rank cost / mean rank cost (blockCost summed over the rank's blocks)
  double edge_cut = 0;   // halo nodes across the faces between blocks of different ranks
  Index blocks = 0;      // active blocks
};

// Imbalance and edge cut of `partition` for the active blocks given as each rank's local (key,
// particle count) list. The blocks are first sent to their owners; each owner then asks the
// owners of its blocks' face neighbours which of them are active (neighbour messages only).
// Collective.
template <int D>
PartitionQuality partitionQuality(MPI_Comm comm, const std::vector<std::pair<BlockKey, double>>& local,
                                  const Partition& partition, int nodesPerBlockFace);

}  // namespace caldera
