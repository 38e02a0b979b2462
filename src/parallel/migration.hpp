// Particle migration: particles whose base block now belongs to another rank move there, one
// message per destination rank (all fields packed together).
#pragma once
#include "core/collective.hpp"
#include "parallel/exchange.hpp"
#include "particles/particles.hpp"

#include <algorithm>
#include <climits>
#include <stdexcept>
#include <string>

namespace caldera {

struct MigrationReport {
  std::size_t sent = 0;    // particles this rank sent
  std::vector<int> peers;  // ranks it sent particles to or received particles from (sorted)
};

// destination[p] is the rank that must own particle p. Collective.
template <int D>
MigrationReport migrate(MPI_Comm comm, Particles<D>& P, const std::vector<int>& destination) {
  int rank, size;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  std::map<int, std::vector<std::size_t>> leaving;
  std::vector<char> keep(P.size(), 1);
  std::map<int, std::vector<PackedWord>> outgoing;
  MigrationReport report;
  // A bad destination or a failed packing on one rank is every rank's error here, before the
  // exchange: a rank that threw inside it would leave the others waiting.
  agreeOnFailure(comm, [&] {
    if (destination.size() != P.size())
      throw std::runtime_error("migrate: " + std::to_string(destination.size()) + " destinations for " +
                             std::to_string(P.size()) + " particles");
    for (std::size_t p = 0; p < P.size(); ++p) {
      if (destination[p] < 0 || destination[p] >= size)
        throw std::runtime_error("migrate: particle " + std::to_string(p) + " sent to rank " +
                               std::to_string(destination[p]) + " of " + std::to_string(size));
      if (destination[p] != rank) {
        leaving[destination[p]].push_back(p);
        keep[p] = 0;
      }
    }
    for (const auto& [r, which] : leaving) {
      if (which.size() * P.wordsPerParticle() > static_cast<std::size_t>(INT_MAX))
        throw std::runtime_error("migrate: more particles to one rank than MPI's int count holds");
      P.pack(which, outgoing[r]);
      report.sent += which.size();
    }
  });
  const auto incoming = sparseExchange(comm, outgoing, 7201);
  if (report.sent) P.compact(keep);
  const int perParticle = P.wordsPerParticle();
  for (const auto& [r, data] : incoming) P.append(data.data(), data.size() / perParticle);
  for (const auto& [r, which] : leaving) report.peers.push_back(r);
  for (const auto& [r, data] : incoming)
    if (!leaving.count(r)) report.peers.push_back(r);
  std::sort(report.peers.begin(), report.peers.end());
  return report;
}

}  // namespace caldera
