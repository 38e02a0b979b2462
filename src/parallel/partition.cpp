#include "parallel/partition.hpp"

#include "core/petsc_check.hpp"

#include <numeric>

namespace caldera {

Partition Partition::spaceFillingCurve(std::vector<std::pair<BlockKey, double>> blocks, int ranks) {
  Partition part(ranks);
  std::sort(blocks.begin(), blocks.end());
  double total = 0;
  for (const auto& b : blocks) total += b.second;
  // Cut after the block where the running weight passes r/ranks of the total.
  double running = 0;
  int r = 1;
  for (std::size_t i = 0; i < blocks.size() && r < ranks; ++i) {
    running += blocks[i].second;
    while (r < ranks && running >= total * r / ranks) {
      part.cuts_[r - 1] = i + 1 < blocks.size() ? blocks[i + 1].first : blocks[i].first + 1;
      ++r;
    }
  }
  return part;
}

std::vector<std::pair<BlockKey, double>> Partition::gather(MPI_Comm comm,
                                                           const std::vector<std::pair<BlockKey, double>>& local) {
  int size;
  CALDERA_MPI(MPI_Comm_size(comm, &size));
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
  std::sort(all.begin(), all.end());
  std::vector<std::pair<BlockKey, double>> merged;
  for (const auto& b : all) {
    if (!merged.empty() && merged.back().first == b.first) merged.back().second += b.second;
    else merged.push_back(b);
  }
  return merged;
}

}  // namespace caldera
