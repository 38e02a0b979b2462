// Grid update of the explicit step: v_i = (m v)_i / m_i + dt g, then the wall conditions; and the
// wall planes that particles are kept behind.
//
// A wall's layer is the `boundaries.cells` node rows nearest its face; they get the wall condition
// on the grid. The wall plane runs through the innermost of them (cells - 1 cells in, at least one
// cell, where the stencil still fits), so a particle on the plane takes most of its velocity from
// walled nodes (quadratic: 7/8). A particle that ends a step beyond the plane is put back on it
// (docs/scene.md, boundaries).
#pragma once
#include "grid/block_grid.hpp"
#include "scene/scene.hpp"

#include <algorithm>

namespace caldera {

// Applies a wall condition to a node velocity; n is the inward normal of the wall.
template <int D>
inline void applyWall(const WallSpec& wall, const Vec<D>& n, Eigen::Ref<Vec<D>> v) {
  if (wall.type == WallType::Sticky) {
    v.setZero();
    return;
  }
  const double vn = v.dot(n);
  if (wall.type == WallType::Separating && vn >= 0) return;  // leaving the wall: free
  v -= vn * n;                                               // no penetration
  if (wall.friction > 0 && vn < 0) {                          // Coulomb: tangential loss <= mu |v_n|
    const double vt = v.norm();
    v *= vt > -wall.friction * vn ? 1 + wall.friction * vn / vt : 0.0;
  }
}

// The fluid side of the walls, per axis: [lower, upper]. On either plane a particle's stencil lies
// inside the lattice for every kernel (one cell from the top, the floor() of the cubic stencil's
// base needs a 1e-3 dx margin).
template <int D>
struct WallPlanes {
  Vec<D> lower, upper;

  explicit WallPlanes(const Scene& scene) {
    const int cells = std::max(scene.boundary_cells - 1, 1);
    for (int a = 0; a < D; ++a) {
      lower[a] = scene.lower[a] + cells * scene.dx;
      upper[a] = scene.upper[a] - (cells + (cells == 1 ? 1e-3 : 0)) * scene.dx;
    }
  }

  bool inside(const Vec<D>& x) const { return (x.array() >= lower.array()).all() && (x.array() <= upper.array()).all(); }

  // Puts a particle beyond a plane back on it. Its velocity is left to the grid, whose layer nodes
  // carry the wall condition: the projection is continuous in x, so runs that differ by round-off
  // (other rank counts) stay within round-off of each other.
  void hold(Vec<D>& x) const { x = x.cwiseMax(lower).cwiseMin(upper); }
};

// Whether a block has nodes in a wall layer (only those need the wall tests).
template <int D>
inline bool nearWall(const BlockLattice<D>& lat, int layer, const IVec<D>& blockCoords) {
  bool near = false;
  for (int a = 0; a < D; ++a)
    near |= blockCoords[a] * lat.B < layer || (blockCoords[a] + 1) * lat.B - 1 > lat.nodes[a] - 1 - layer;
  return near;
}

// Calls f(wall, a, n) for every wall whose layer holds the node at lattice coordinates c: the wall
// normal to axis a with inward normal n, lower faces before upper ones, axis by axis.
template <int D, class F>
inline void forEachWallAt(const BlockLattice<D>& lat, const Scene& scene, const IVec<D>& c, F f) {
  const int layer = scene.boundary_cells;
  for (int a = 0; a < D; ++a) {
    if (c[a] < layer) f(scene.walls[2 * a], a, Vec<D>::Unit(a));
    if (c[a] > lat.nodes[a] - 1 - layer) f(scene.walls[2 * a + 1], a, Vec<D>(-Vec<D>::Unit(a)));
  }
}

template <int D>
void updateGridVelocity(const BlockGrid<D>& grid, const Scene& scene, const Vec<D>& gravity, double dt,
                        double* nodes) {
  constexpr int K = D + 1;
  const auto& lat = grid.lattice();
  const int NB = grid.nodesPerBlock();
  for (int b = 0; b < grid.ownedBlocks(); ++b) {
    const IVec<D> bc = BlockLattice<D>::coords(grid.blockKey(b));
    const bool walled = nearWall<D>(lat, scene.boundary_cells, bc);
    for (int j = 0; j < NB; ++j) {
      double* n = nodes + (static_cast<std::size_t>(b) * NB + j) * K;
      if (n[0] <= 0) continue;
      Eigen::Map<Vec<D>> v(n + 1);
      v = v / n[0] + dt * gravity;
      if (!walled) continue;
      forEachWallAt<D>(lat, scene, lat.node(bc, j), [&](const WallSpec& wall, int, const Vec<D>& normal) {
        applyWall<D>(wall, normal, v);
      });
    }
  }
}

}  // namespace caldera
