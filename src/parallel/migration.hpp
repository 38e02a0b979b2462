// Particle migration: particles whose base block now belongs to another rank move there, one
// message per destination rank (all fields packed together).
#pragma once
#include "parallel/exchange.hpp"
#include "particles/particles.hpp"

#include <algorithm>

namespace caldera {

struct MigrationReport {
  std::size_t sent = 0;    // particles this rank sent
  std::vector<int> peers;  // ranks it sent particles to or received particles from (sorted)
};

// destination[p] is the rank that must own particle p. Collective.
template <int D>
MigrationReport migrate(MPI_Comm comm, Particles<D>& P, const std::vector<int>& destination) {
  int rank;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  std::map<int, std::vector<std::size_t>> leaving;
  std::vector<char> keep(P.size(), 1);
  for (std::size_t p = 0; p < P.size(); ++p)
    if (destination[p] != rank) {
      leaving[destination[p]].push_back(p);
      keep[p] = 0;
    }
  std::map<int, std::vector<double>> outgoing;
  MigrationReport report;
  for (const auto& [r, which] : leaving) {
    P.pack(which, outgoing[r]);
    report.sent += which.size();
  }
  const auto incoming = sparseExchange(comm, outgoing, 7201);
  if (report.sent) P.compact(keep);
  const int perParticle = P.doublesPerParticle();
  for (const auto& [r, data] : incoming) P.append(data.data(), data.size() / perParticle);
  for (const auto& [r, which] : leaving) report.peers.push_back(r);
  for (const auto& [r, data] : incoming)
    if (!leaving.count(r)) report.peers.push_back(r);
  std::sort(report.peers.begin(), report.peers.end());
  return report;
}

}  // namespace caldera
