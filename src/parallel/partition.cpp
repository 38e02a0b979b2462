#include "parallel/partition.hpp"

#include "core/petsc_check.hpp"
#include "parallel/exchange.hpp"

#include <cmath>
#include <numeric>
#include <unordered_set>

namespace caldera {
namespace {

int commSize(MPI_Comm comm) {
  int size;
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  return size;
}

// Sorted by key, duplicates summed.
std::vector<std::pair<BlockKey, double>> merged(std::vector<std::pair<BlockKey, double>> blocks) {
  std::sort(blocks.begin(), blocks.end());
  std::vector<std::pair<BlockKey, double>> out;
  for (const auto& b : blocks) {
    if (!out.empty() && out.back().first == b.first) out.back().second += b.second;
    else out.push_back(b);
  }
  return out;
}

}  // namespace

Partition Partition::spaceFillingCurve(MPI_Comm comm, std::vector<std::pair<BlockKey, double>> local) {
  const int ranks = commSize(comm);
  Partition part(ranks);
  if (ranks == 1) return part;
  local = merged(std::move(local));
  // below[i]: local cost of the blocks with key < local[i].first.
  std::vector<double> below(local.size() + 1, 0);
  for (std::size_t i = 0; i < local.size(); ++i) below[i + 1] = below[i] + blockCost(local[i].second);
  auto localBelow = [&](BlockKey k) {
    return below[std::lower_bound(local.begin(), local.end(), std::make_pair(k, -HUGE_VAL)) - local.begin()];
  };
  // The key span and the total cost (costs are sums of integers: exact in any order).
  unsigned long long span[2] = {local.empty() ? 0ull : ~static_cast<unsigned long long>(local.front().first),
                                local.empty() ? 0ull : static_cast<unsigned long long>(local.back().first) + 1};
  unsigned long long globalSpan[2];
  CALDERA_MPI(MPI_Allreduce(span, globalSpan, 2, MPI_UNSIGNED_LONG_LONG, MPI_MAX, comm));
  double total = 0;
  CALDERA_MPI(MPI_Allreduce(&below.back(), &total, 1, MPI_DOUBLE, MPI_SUM, comm));
  if (total <= 0) return part;  // no blocks: everything on rank 0
  // Cut r is the smallest key k with cost(keys < k) >= total r / ranks, so the block whose cost
  // passes the target stays below the cut. Invariant: cost(< lo) < target <= cost(< hi).
  const int n = ranks - 1;
  std::vector<BlockKey> lo(n, ~globalSpan[0]), hi(n, globalSpan[1]);
  for (BlockKey& k : lo) k = k == 0 ? 0 : k - 1;  // cost(< first key) = 0 < target
  std::vector<double> mine(n), cost(n);
  for (;;) {
    bool done = true;
    for (int r = 0; r < n; ++r) {
      const BlockKey mid = lo[r] + (hi[r] - lo[r]) / 2;
      done = done && hi[r] - lo[r] <= 1;
      mine[r] = localBelow(mid);
    }
    if (done) break;  // every rank sees the same lo/hi: the loop ends together
    CALDERA_MPI(MPI_Allreduce(mine.data(), cost.data(), n, MPI_DOUBLE, MPI_SUM, comm));
    for (int r = 0; r < n; ++r) {
      if (hi[r] - lo[r] <= 1) continue;
      const BlockKey mid = lo[r] + (hi[r] - lo[r]) / 2;
      (cost[r] >= total * (r + 1) / ranks ? hi[r] : lo[r]) = mid;
    }
  }
  part.cuts_ = hi;
  return part;
}

std::vector<std::pair<BlockKey, double>> Partition::gather(MPI_Comm comm,
                                                           const std::vector<std::pair<BlockKey, double>>& local) {
  const int size = commSize(comm);
  std::vector<unsigned long long> keys(local.size());
  std::vector<double> weights(local.size());
  for (std::size_t i = 0; i < local.size(); ++i) {
    keys[i] = local[i].first;
    weights[i] = local[i].second;
  }
  int n = static_cast<int>(local.size());
  std::vector<int> counts(size), offsets(size);
  CALDERA_MPI(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm));
  std::exclusive_scan(counts.begin(), counts.end(), offsets.begin(), 0);
  const int total = offsets.back() + counts.back();
  std::vector<unsigned long long> allKeys(total);
  std::vector<double> allWeights(total);
  CALDERA_MPI(MPI_Allgatherv(keys.data(), n, MPI_UNSIGNED_LONG_LONG, allKeys.data(), counts.data(),
                             offsets.data(), MPI_UNSIGNED_LONG_LONG, comm));
  CALDERA_MPI(MPI_Allgatherv(weights.data(), n, MPI_DOUBLE, allWeights.data(), counts.data(), offsets.data(),
                             MPI_DOUBLE, comm));
  std::vector<std::pair<BlockKey, double>> all(total);
  for (int i = 0; i < total; ++i) all[i] = {allKeys[i], allWeights[i]};
  return merged(std::move(all));
}

template <int D>
PartitionQuality partitionQuality(MPI_Comm comm, const std::vector<std::pair<BlockKey, double>>& local,
                                  const Partition& partition, int nodesPerBlockFace) {
  int rank;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  // 1. Every block to its owner, with its particle count.
  std::map<int, std::vector<long long>> keysOut;
  std::map<int, std::vector<double>> countsOut;
  for (const auto& [key, count] : local) {
    const int o = partition.owner(key);
    keysOut[o].push_back(static_cast<long long>(key));
    countsOut[o].push_back(count);
  }
  const auto keysIn = sparseExchange(comm, keysOut, 7301);
  const auto countsIn = sparseExchange(comm, countsOut, 7302);
  std::unordered_map<BlockKey, double> owned;
  for (const auto& [from, keys] : keysIn)
    for (std::size_t i = 0; i < keys.size(); ++i) owned[static_cast<BlockKey>(keys[i])] += countsIn.at(from)[i];
  // 2. Ask the owners of the face neighbours which are active: each cut face is found from both sides.
  std::map<int, std::vector<long long>> asked;
  for (const auto& b : owned)
    BlockLattice<D>::forEachFaceNeighbour(b.first, [&](BlockKey k) {
      const int o = partition.owner(k);
      if (o != rank) asked[o].push_back(static_cast<long long>(k));
    });
  double sums[3] = {0, 0, static_cast<double>(owned.size())};  // cut faces (twice), cost, blocks
  for (const auto& [from, keys] : sparseExchange(comm, asked, 7303))
    for (long long k : keys) sums[0] += owned.count(static_cast<BlockKey>(k));
  for (const auto& b : owned) sums[1] += blockCost(b.second);
  double global[3], worst = 0;
  CALDERA_MPI(MPI_Allreduce(sums, global, 3, MPI_DOUBLE, MPI_SUM, comm));
  CALDERA_MPI(MPI_Allreduce(&sums[1], &worst, 1, MPI_DOUBLE, MPI_MAX, comm));
  PartitionQuality q;
  const double mean = global[1] / commSize(comm);
  q.imbalance = mean > 0 ? worst / mean : 1;
  q.edge_cut = global[0] / 2 * nodesPerBlockFace;
  q.blocks = static_cast<Index>(global[2]);
  return q;
}

template PartitionQuality partitionQuality<2>(MPI_Comm, const std::vector<std::pair<BlockKey, double>>&,
                                              const Partition&, int);
template PartitionQuality partitionQuality<3>(MPI_Comm, const std::vector<std::pair<BlockKey, double>>&,
                                              const Partition&, int);

}  // namespace caldera
