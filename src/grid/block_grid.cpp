#include "grid/block_grid.hpp"

#include "core/petsc_check.hpp"
#include "parallel/exchange.hpp"

#include <algorithm>

namespace caldera {

template <int D>
BlockGrid<D>::BlockGrid(MPI_Comm comm, const BlockLattice<D>& lattice)
    : comm_(comm), lattice_(lattice), nodesPerBlock_(lattice.nodesPerBlock()) {
  CALDERA_MPI(MPI_Comm_rank(comm, &rank_));
}

template <int D>
BlockGrid<D>::~BlockGrid() {
  for (auto& t : units_)
    if (t != MPI_DATATYPE_NULL) MPI_Type_free(&t);
}

template <int D>
void BlockGrid<D>::activate(const Vec<D>* x, std::size_t count, int width, const Partition& partition) {
  // 1. Base blocks of the particles, with the +1 neighbours their stencils reach (a bit per axis).
  // Particles usually come sorted by block: look a block up only when it differs from the last one.
  std::unordered_map<BlockKey, unsigned> reach;
  std::vector<BlockKey> particleKey(count);
  unsigned* shifts = nullptr;
  for (std::size_t p = 0; p < count; ++p) {
    const IVec<D> base = baseNode(x[p], width);
    particleKey[p] = blockOf(base);
    if (p == 0 || particleKey[p] != particleKey[p - 1]) shifts = &reach[particleKey[p]];
    *shifts |= 1u << reachBits(base, width);  // which neighbour-shift combinations are needed
  }
  // 2. Every block a stencil touches: owned ones are kept, the others are ghosts.
  std::vector<BlockKey> mine, ghosts;
  std::unordered_map<BlockKey, char> seen;
  for (const auto& [key, shifts] : reach) {
    const IVec<D> b = BlockLattice<D>::coords(key);
    for (unsigned s = 0; s < kNeighbours; ++s) {
      bool needed = false;  // block b+s is touched if some used shift set contains s
      for (unsigned used = 0; used < kNeighbours; ++used)
        if ((shifts >> used & 1u) && (s & ~used) == 0) needed = true;
      if (!needed) continue;
      IVec<D> n = b;
      for (int a = 0; a < D; ++a) n[a] += (s >> a) & 1;
      const BlockKey k = BlockLattice<D>::key(n);
      if (seen.emplace(k, 1).second) (partition.owner(k) == rank_ ? mine : ghosts).push_back(k);
    }
  }
  // 3. Tell owners which of their blocks we hold as ghosts; they activate them and reply with
  //    their local block index.
  std::map<int, std::vector<long long>> requests;
  std::sort(ghosts.begin(), ghosts.end());
  for (BlockKey k : ghosts) requests[partition.owner(k)].push_back(static_cast<long long>(k));
  const auto requested = sparseExchange(comm_, requests, 7101);
  for (const auto& [rank, keys] : requested)
    for (long long k : keys)
      if (seen.emplace(static_cast<BlockKey>(k), 1).second) mine.push_back(static_cast<BlockKey>(k));
  std::sort(mine.begin(), mine.end());
  keys_ = mine;
  owned_ = static_cast<int>(mine.size());
  keys_.insert(keys_.end(), ghosts.begin(), ghosts.end());
  local_.clear();
  local_.reserve(keys_.size() * 2);
  for (std::size_t i = 0; i < keys_.size(); ++i) local_[keys_[i]] = static_cast<int>(i);

  std::map<int, std::vector<long long>> replies;
  for (const auto& [rank, keys] : requested)
    for (long long k : keys) replies[rank].push_back(local_.at(static_cast<BlockKey>(k)));
  const auto remoteIndex = sparseExchange(comm_, replies, 7102);

  // 4. Neighbour tables (local block of b + shift) and each particle's base block.
  neighbours_.assign(keys_.size() * kNeighbours, -1);
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const IVec<D> b = BlockLattice<D>::coords(keys_[i]);
    for (int s = 0; s < kNeighbours; ++s) {
      IVec<D> n = b;
      for (int a = 0; a < D; ++a) n[a] += (s >> a) & 1;
      auto it = local_.find(BlockLattice<D>::key(n));
      if (it != local_.end()) neighbours_[i * kNeighbours + s] = it->second;
    }
  }
  particleBlock_.resize(count);
  for (std::size_t p = 0; p < count; ++p)
    particleBlock_[p] = p > 0 && particleKey[p] == particleKey[p - 1] ? particleBlock_[p - 1] : local_.at(particleKey[p]);

  // 5. The halo: every ghost node is a leaf whose root is the same node on the owner.
  std::vector<PetscInt> leaves;
  std::vector<PetscSFNode> roots;
  leaves.reserve(ghosts.size() * nodesPerBlock_);
  roots.reserve(ghosts.size() * nodesPerBlock_);
  for (const auto& [rank, indices] : remoteIndex) {
    const auto& keys = requests.at(rank);
    for (std::size_t j = 0; j < keys.size(); ++j) {
      const int lb = local_.at(static_cast<BlockKey>(keys[j]));
      for (int n = 0; n < nodesPerBlock_; ++n) {
        leaves.push_back(static_cast<PetscInt>(lb) * nodesPerBlock_ + n);
        roots.push_back({rank, static_cast<PetscInt>(indices[j] * nodesPerBlock_ + n)});
      }
    }
  }
  haloRanks_.clear();
  for (const auto& r : requests) haloRanks_.push_back(r.first);
  for (const auto& r : requested)
    if (!requests.count(r.first)) haloRanks_.push_back(r.first);
  std::sort(haloRanks_.begin(), haloRanks_.end());
  CALDERA_PETSC(PetscSFCreate(comm_, halo_.out()));  // destroys the previous grid's
  CALDERA_PETSC(PetscSFSetGraph(halo_, static_cast<PetscInt>(ownedNodes()), static_cast<PetscInt>(leaves.size()),
                                leaves.data(), PETSC_COPY_VALUES, roots.data(), PETSC_COPY_VALUES));
  CALDERA_PETSC(PetscSFSetUp(halo_));
}

template <int D>
MPI_Datatype BlockGrid<D>::unit(int components) const {
  if (components == 1) return MPI_DOUBLE;
  if (static_cast<int>(units_.size()) <= components) units_.resize(components + 1, MPI_DATATYPE_NULL);
  if (units_[components] == MPI_DATATYPE_NULL) {
    CALDERA_MPI(MPI_Type_contiguous(components, MPI_DOUBLE, &units_[components]));
    CALDERA_MPI(MPI_Type_commit(&units_[components]));
  }
  return units_[components];
}

template <int D>
void BlockGrid<D>::sumGhostsToOwners(double* field, int components) const {
  // Roots are the owned nodes at the front of the array, leaves the ghost nodes behind them.
  CALDERA_PETSC(PetscSFReduceBegin(halo_, unit(components), field, field, MPI_SUM));
  CALDERA_PETSC(PetscSFReduceEnd(halo_, unit(components), field, field, MPI_SUM));
}

template <int D>
void BlockGrid<D>::copyOwnersToGhosts(double* field, int components) const {
  CALDERA_PETSC(PetscSFBcastBegin(halo_, unit(components), field, field, MPI_REPLACE));
  CALDERA_PETSC(PetscSFBcastEnd(halo_, unit(components), field, field, MPI_REPLACE));
}

template class BlockGrid<2>;
template class BlockGrid<3>;

}  // namespace caldera
