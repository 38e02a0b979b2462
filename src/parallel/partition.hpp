// Which rank owns which block. Every rank holds the same Partition, so the owner of any block is
// known without communication: a space-filling-curve split (cuts on the Morton key) covers every
// block, and an explicit assignment (from METIS) may override it for the blocks active when the
// partition was made. A particle is owned by the owner of the block holding its base node.
#pragma once
#include "core/block_lattice.hpp"

#include <algorithm>
#include <mpi.h>
#include <unordered_map>
#include <vector>

namespace caldera {

class Partition {
 public:
  Partition() = default;
  explicit Partition(int ranks) : cuts_(ranks > 0 ? ranks - 1 : 0, ~BlockKey(0)) {}

  int owner(BlockKey k) const {
    if (!assigned_.empty()) {
      auto it = assigned_.find(k);
      if (it != assigned_.end()) return it->second;
    }
    return static_cast<int>(std::upper_bound(cuts_.begin(), cuts_.end(), k) - cuts_.begin());
  }

  // Split the curve into parts of equal weight. blocks: (key, weight) of the active blocks of all
  // ranks, identical on every rank.
  static Partition spaceFillingCurve(std::vector<std::pair<BlockKey, double>> blocks, int ranks);
  // Gathers the local (key, weight) lists of all ranks (sorted by key, duplicates summed).
  static std::vector<std::pair<BlockKey, double>> gather(MPI_Comm comm,
                                                        const std::vector<std::pair<BlockKey, double>>& local);

  void assign(std::unordered_map<BlockKey, int> explicitOwners) { assigned_ = std::move(explicitOwners); }
  const std::vector<BlockKey>& cuts() const { return cuts_; }
  const std::unordered_map<BlockKey, int>& assigned() const { return assigned_; }

 private:
  std::vector<BlockKey> cuts_;  // rank r owns keys in [cuts[r-1], cuts[r])
  std::unordered_map<BlockKey, int> assigned_;
};

}  // namespace caldera
