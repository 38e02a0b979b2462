// The rank-local sparse grid: the blocks this rank owns and the ghost blocks its particles' stencils
// reach into. Node values live in one array per field, block after block (owned blocks first), so a
// block's nodes are contiguous. The halo is a PetscSF from ghost nodes (leaves) to their owners'
// nodes (roots): P2G results are summed onto owners, grid results copied back to ghosts.
#pragma once
#include "core/block_lattice.hpp"
#include "core/petsc_handle.hpp"
#include "parallel/partition.hpp"

#include <petscsf.h>
#include <unordered_map>
#include <vector>

namespace caldera {

template <int D>
class BlockGrid {
 public:
  static constexpr int kNeighbours = 1 << D;  // a stencil reaches the +0/+1 block along each axis

  BlockGrid(MPI_Comm comm, const BlockLattice<D>& lattice);
  ~BlockGrid();
  BlockGrid(const BlockGrid&) = delete;
  BlockGrid& operator=(const BlockGrid&) = delete;

  // Activates the blocks touched by the stencils (width nodes per axis) of the particles at x, which
  // must all be owned by this rank under `partition`. Builds ghosts and the halo. Collective.
  void activate(const Vec<D>* x, std::size_t count, int width, const Partition& partition);

  // Base node of a stencil of `width` nodes for a particle at x (grid units: floor(xg - (width-2)/2)).
  IVec<D> baseNode(const Vec<D>& x, int width) const {
    IVec<D> b;
    for (int a = 0; a < D; ++a)
      b[a] = static_cast<int>(std::floor((x[a] - lattice_.lower[a]) / lattice_.dx - 0.5 * (width - 2)));
    return b;
  }
  // Which +1 neighbour blocks (bit a: along axis a) a stencil with this base node reaches.
  unsigned reachBits(const IVec<D>& base, int width) const {
    unsigned bits = 0;
    for (int a = 0; a < D; ++a)
      if ((base[a] & (lattice_.B - 1)) + width - 1 >= lattice_.B) bits |= 1u << a;
    return bits;
  }
  BlockKey blockOf(const IVec<D>& node) const {
    IVec<D> b;
    for (int a = 0; a < D; ++a) b[a] = node[a] >> lattice_.log2B;
    return BlockLattice<D>::key(b);
  }

  // Local blocks at +0/+1 along each axis of a local block (index: bit a = shift along axis a).
  const int* neighbourTable(int localBlock) const { return neighbours_.data() + localBlock * kNeighbours; }

  // Halo operations on a field with `components` doubles per node. Collective.
  void sumGhostsToOwners(double* field, int components) const;
  void copyOwnersToGhosts(double* field, int components) const;

  const BlockLattice<D>& lattice() const { return lattice_; }
  MPI_Comm comm() const { return comm_; }
  int nodesPerBlock() const { return nodesPerBlock_; }
  int ownedBlocks() const { return owned_; }
  int localBlocks() const { return static_cast<int>(keys_.size()); }
  std::size_t ownedNodes() const { return static_cast<std::size_t>(owned_) * nodesPerBlock_; }
  std::size_t localNodes() const { return keys_.size() * static_cast<std::size_t>(nodesPerBlock_); }
  BlockKey blockKey(int localBlock) const { return keys_[localBlock]; }
  // Local block of each particle's base node, from the last activate().
  const std::vector<int>& particleBlock() const { return particleBlock_; }
  IVec<D> nodeCoords(std::size_t localNode) const {
    return lattice_.node(BlockLattice<D>::coords(keys_[localNode / nodesPerBlock_]),
                         static_cast<int>(localNode % nodesPerBlock_));
  }
  Vec<D> nodePosition(std::size_t localNode) const { return lattice_.position(nodeCoords(localNode)); }
  PetscSF halo() const { return halo_; }
  // Ranks this rank exchanges halo data with (sorted; the scaling tests and report).
  const std::vector<int>& haloRanks() const { return haloRanks_; }
  int haloNeighbours() const { return static_cast<int>(haloRanks_.size()); }
  std::size_t ghostNodes() const { return localNodes() - ownedNodes(); }

 private:
  MPI_Datatype unit(int components) const;

  MPI_Comm comm_;
  int rank_ = 0;
  BlockLattice<D> lattice_;
  int nodesPerBlock_;
  std::vector<BlockKey> keys_;  // local blocks: owned (sorted) then ghosts (sorted)
  int owned_ = 0;
  std::unordered_map<BlockKey, int> local_;
  std::vector<int> neighbours_;  // kNeighbours per local block, -1 where not active
  std::vector<int> particleBlock_;
  SfHandle halo_;
  std::vector<int> haloRanks_;
  mutable std::vector<MPI_Datatype> units_;  // contiguous types by component count
};

}  // namespace caldera
