// What a scene will need in memory, estimated from the scene alone before anything is seeded or
// allocated, so that a scene far beyond the machine (1e11 particles, a 1e5^3 grid) is refused at
// once instead of hanging in the set-up or being killed by the kernel. The estimate is an upper
// bound of the order of what a run uses, not a measurement (docs/scene.md, "Limits").
#pragma once
#include "scene/scene.hpp"

#include <mpi.h>

#include <string>

namespace caldera {

struct MemoryEstimate {
  double particles = 0, bytes_per_particle = 0;  // particle state plus the seeding's copy
  double nodes = 0, bytes_per_node = 0;          // the blocks the bodies' extent touches
  double total() const { return particles * bytes_per_particle + nodes * bytes_per_node; }
  std::string describe() const;  // "12.3 GiB (4e8 particles x 184 B + ...)"
};

MemoryEstimate estimateMemory(const Scene& scene);

// The physical memory of this host (sysconf; /proc/meminfo's MemTotal), in bytes.
double hostMemory();

// "24G", "512M", "1.5T", "1000000" (bytes; K, M, G, T are powers of 1024); InputError naming the
// option otherwise.
double parseMemorySize(const std::string& option, const std::string& text);

// Throws InputError (on every rank alike) with the estimate when the share of the ranks on any
// host exceeds that host's memory, or the whole estimate exceeds maxBytes (> 0: --max-memory).
// Collective over comm.
void refuseIfTooLarge(MPI_Comm comm, const Scene& scene, const MemoryEstimate& e, double maxBytes);

}  // namespace caldera
