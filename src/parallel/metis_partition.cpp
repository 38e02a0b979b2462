#include "parallel/metis_partition.hpp"

#include "core/petsc_check.hpp"

#include <metis.h>

#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace caldera {
namespace {

constexpr double kGridCost = 1;  // a block costs about one particle's work even when empty

// The face-neighbour graph of the blocks in CSR form (METIS's input).
template <int D>
void blockGraph(const std::vector<std::pair<BlockKey, double>>& blocks, std::vector<idx_t>& xadj,
                std::vector<idx_t>& adjncy) {
  std::unordered_map<BlockKey, idx_t> index;
  for (std::size_t i = 0; i < blocks.size(); ++i) index[blocks[i].first] = static_cast<idx_t>(i);
  xadj.assign(1, 0);
  adjncy.clear();
  for (const auto& b : blocks) {
    const IVec<D> c = BlockLattice<D>::coords(b.first);
    for (int a = 0; a < D; ++a)
      for (int s : {-1, 1}) {
        IVec<D> n = c;
        n[a] += s;
        if (n[a] < 0) continue;
        auto it = index.find(BlockLattice<D>::key(n));
        if (it != index.end()) adjncy.push_back(it->second);
      }
    xadj.push_back(static_cast<idx_t>(adjncy.size()));
  }
}

}  // namespace

template <int D>
Partition metisPartition(MPI_Comm comm, const std::vector<std::pair<BlockKey, double>>& blocks, int ranks,
                         const Partition& previous, int nodesPerBlockFace) {
  int rank;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  std::vector<int> part(blocks.size(), 0);
  if (rank == 0 && ranks > 1 && static_cast<int>(blocks.size()) >= ranks) {
    std::vector<idx_t> xadj, adjncy;
    blockGraph<D>(blocks, xadj, adjncy);
    std::vector<idx_t> vwgt(blocks.size()), adjwgt(adjncy.size(), nodesPerBlockFace), result(blocks.size());
    for (std::size_t i = 0; i < blocks.size(); ++i) vwgt[i] = static_cast<idx_t>(std::llround(blocks[i].second + kGridCost));
    idx_t n = static_cast<idx_t>(blocks.size()), ncon = 1, nparts = ranks, objval = 0;
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1;
    options[METIS_OPTION_UFACTOR] = 10;  // allow 1% imbalance
    const int status = METIS_PartGraphKway(&n, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr,
                                           adjwgt.data(), &nparts, nullptr, nullptr, options, &objval,
                                           result.data());
    if (status != METIS_OK) {  // METIS can fail on awkward small graphs: fall back to the curve
      std::fprintf(stderr, "caldera: METIS_PartGraphKway failed (status %d); using the space-filling curve\n", status);
      for (std::size_t i = 0; i < blocks.size(); ++i) result[i] = -1;
    }
    // Relabel: greedily match new parts to old owners by the particle weight they share.
    std::vector<double> overlap(static_cast<std::size_t>(ranks) * ranks, 0);
    for (std::size_t i = 0; i < blocks.size(); ++i)
      if (result[i] >= 0) overlap[result[i] * ranks + previous.owner(blocks[i].first)] += blocks[i].second + kGridCost;
    std::vector<int> label(ranks, -1);
    std::vector<char> taken(ranks, 0);
    for (int k = 0; k < ranks; ++k) {
      double best = -1;
      int bp = 0, bo = 0;
      for (int p = 0; p < ranks; ++p)
        for (int o = 0; o < ranks; ++o)
          if (label[p] < 0 && !taken[o] && overlap[p * ranks + o] > best) {
            best = overlap[p * ranks + o];
            bp = p;
            bo = o;
          }
      label[bp] = bo;
      taken[bo] = 1;
    }
    const Partition curve = Partition::spaceFillingCurve(blocks, ranks);
    for (std::size_t i = 0; i < blocks.size(); ++i)
      part[i] = result[i] >= 0 ? label[result[i]] : curve.owner(blocks[i].first);
  } else if (rank == 0) {
    for (std::size_t i = 0; i < blocks.size(); ++i) part[i] = previous.owner(blocks[i].first);
  }
  CALDERA_MPI(MPI_Bcast(part.data(), static_cast<int>(part.size()), MPI_INT, 0, comm));
  // Blocks that become active later fall back to the curve split.
  Partition out = Partition::spaceFillingCurve(blocks, ranks);
  std::unordered_map<BlockKey, int> owners;
  owners.reserve(blocks.size() * 2);
  for (std::size_t i = 0; i < blocks.size(); ++i) owners[blocks[i].first] = part[i];
  out.assign(std::move(owners));
  return out;
}

template <int D>
PartitionQuality partitionQuality(const std::vector<std::pair<BlockKey, double>>& blocks, const Partition& partition,
                                  int ranks, int nodesPerBlockFace) {
  PartitionQuality q;
  std::vector<double> load(ranks, 0);
  std::unordered_map<BlockKey, int> owner;
  for (const auto& b : blocks) {
    owner[b.first] = partition.owner(b.first);
    load[owner[b.first]] += b.second + kGridCost;
  }
  const double mean = std::accumulate(load.begin(), load.end(), 0.0) / ranks;
  q.imbalance = mean > 0 ? *std::max_element(load.begin(), load.end()) / mean : 1;
  for (const auto& b : blocks) {
    const IVec<D> c = BlockLattice<D>::coords(b.first);
    for (int a = 0; a < D; ++a) {  // each face once: the +1 neighbour
      IVec<D> n = c;
      n[a] += 1;
      auto it = owner.find(BlockLattice<D>::key(n));
      if (it != owner.end() && it->second != owner[b.first]) q.edge_cut += nodesPerBlockFace;
    }
  }
  q.blocks = static_cast<Index>(blocks.size());
  return q;
}

template Partition metisPartition<2>(MPI_Comm, const std::vector<std::pair<BlockKey, double>>&, int, const Partition&, int);
template Partition metisPartition<3>(MPI_Comm, const std::vector<std::pair<BlockKey, double>>&, int, const Partition&, int);
template PartitionQuality partitionQuality<2>(const std::vector<std::pair<BlockKey, double>>&, const Partition&, int, int);
template PartitionQuality partitionQuality<3>(const std::vector<std::pair<BlockKey, double>>&, const Partition&, int, int);

}  // namespace caldera
