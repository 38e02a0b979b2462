#include "parallel/metis_partition.hpp"

#include "core/petsc_check.hpp"
#include "core/signal_guard.hpp"

#include <metis.h>

#include <cstdio>
#include <map>
#include <stdexcept>

namespace caldera {
namespace {

// The face-neighbour graph of the blocks in CSR form (METIS's input).
template <int D>
void blockGraph(const std::vector<std::pair<BlockKey, double>>& blocks, std::vector<idx_t>& xadj,
                std::vector<idx_t>& adjncy) {
  std::unordered_map<BlockKey, idx_t> index;
  for (std::size_t i = 0; i < blocks.size(); ++i) index[blocks[i].first] = static_cast<idx_t>(i);
  xadj.assign(1, 0);
  adjncy.clear();
  for (const auto& b : blocks) {
    BlockLattice<D>::forEachFaceNeighbour(b.first, [&](BlockKey k) {
      auto it = index.find(k);
      if (it != index.end()) adjncy.push_back(it->second);
    });
    xadj.push_back(static_cast<idx_t>(adjncy.size()));
  }
}

// Greedy matching of new parts to old owners, largest shared cost first (ties: lowest part, then
// lowest owner). Only the non-zero overlaps are stored: O(blocks log blocks + ranks), not ranks³.
std::vector<int> relabel(const std::vector<std::pair<BlockKey, double>>& blocks, const std::vector<idx_t>& part,
                         const Partition& previous, int ranks) {
  std::map<std::pair<int, int>, double> overlap;
  for (std::size_t i = 0; i < blocks.size(); ++i)
    overlap[{static_cast<int>(part[i]), previous.owner(blocks[i].first)}] += blockCost(blocks[i].second);
  std::vector<std::pair<double, std::pair<int, int>>> order;
  order.reserve(overlap.size());
  for (const auto& [po, w] : overlap) order.push_back({-w, po});
  std::sort(order.begin(), order.end());
  std::vector<int> label(ranks, -1);
  std::vector<char> taken(ranks, 0);
  for (const auto& [w, po] : order)
    if (label[po.first] < 0 && !taken[po.second]) {
      label[po.first] = po.second;
      taken[po.second] = 1;
    }
  int free = 0;  // parts sharing nothing with a free owner take the free owners in order
  for (int p = 0; p < ranks; ++p)
    if (label[p] < 0) {
      while (taken[free]) ++free;
      label[p] = free;
      taken[free] = 1;
    }
  return label;
}

}  // namespace

template <int D>
std::unordered_map<BlockKey, int> metisOwners(MPI_Comm comm, const std::vector<std::pair<BlockKey, double>>& blocks,
                                              const Partition& previous, int nodesPerBlockFace) {
  int rank, ranks;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  CALDERA_MPI(MPI_Comm_size(comm, &ranks));
  std::vector<int> part(blocks.size(), 0);
  if (rank == 0 && ranks > 1 && static_cast<int>(blocks.size()) >= ranks) {
    std::vector<idx_t> xadj, adjncy;
    blockGraph<D>(blocks, xadj, adjncy);
    std::vector<idx_t> vwgt(blocks.size()), adjwgt(adjncy.size(), nodesPerBlockFace), result(blocks.size());
    for (std::size_t i = 0; i < blocks.size(); ++i) vwgt[i] = static_cast<idx_t>(std::llround(blockCost(blocks[i].second)));
    idx_t n = static_cast<idx_t>(blocks.size()), ncon = 1, nparts = ranks, objval = 0;
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1;
    options[METIS_OPTION_UFACTOR] = 10;  // allow 1% imbalance
    const StopSignalGuard keep;  // METIS replaces the SIGTERM handler (core/signal_guard.hpp)
    const int status = METIS_PartGraphKway(&n, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr,
                                           adjwgt.data(), &nparts, nullptr, nullptr, options, &objval,
                                           result.data());
    if (status == METIS_OK) {
      const std::vector<int> label = relabel(blocks, result, previous, ranks);
      for (std::size_t i = 0; i < blocks.size(); ++i) part[i] = label[result[i]];
    } else {  // METIS can fail on awkward small graphs: the blocks keep their owners
      std::fprintf(stderr, "caldera: METIS_PartGraphKway failed (status %d); keeping the partition\n", status);
      for (std::size_t i = 0; i < blocks.size(); ++i) part[i] = previous.owner(blocks[i].first);
    }
  } else if (rank == 0) {
    for (std::size_t i = 0; i < blocks.size(); ++i) part[i] = previous.owner(blocks[i].first);
  }
  CALDERA_MPI(MPI_Bcast(part.data(), static_cast<int>(part.size()), MPI_INT, 0, comm));
  std::unordered_map<BlockKey, int> owners;
  owners.reserve(blocks.size() * 2);
  for (std::size_t i = 0; i < blocks.size(); ++i) owners[blocks[i].first] = part[i];
  return owners;
}

template std::unordered_map<BlockKey, int> metisOwners<2>(MPI_Comm, const std::vector<std::pair<BlockKey, double>>&,
                                                          const Partition&, int);
template std::unordered_map<BlockKey, int> metisOwners<3>(MPI_Comm, const std::vector<std::pair<BlockKey, double>>&,
                                                          const Partition&, int);

}  // namespace caldera
