// Particle migration: particles whose base block now belongs to another rank move there, one
// message per destination rank (all fields packed together).
#pragma once
#include "parallel/exchange.hpp"
#include "particles/particles.hpp"

namespace caldera {

// destination[p] is the rank that must own particle p; returns how many particles this rank sent.
template <int D>
std::size_t migrate(MPI_Comm comm, Particles<D>& P, const std::vector<int>& destination) {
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
  std::size_t sent = 0;
  for (const auto& [r, which] : leaving) {
    P.pack(which, outgoing[r]);
    sent += which.size();
  }
  const auto incoming = sparseExchange(comm, outgoing, 7201);
  if (sent) P.compact(keep);
  const int perParticle = P.doublesPerParticle();
  for (const auto& [r, data] : incoming) P.append(data.data(), data.size() / perParticle);
  return sent;
}

}  // namespace caldera
