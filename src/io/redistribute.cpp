#include "io/redistribute.hpp"

#include "io/hdf5_file.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>

namespace caldera {

IdBlock idBlock(Index total, int size, int rank) {
  return {total * rank / size, total * (rank + 1) / size};
}

int idOwner(Index id, Index total, int size) {
  int r = static_cast<int>(std::min<Index>(size - 1, id * size / std::max<Index>(total, 1)));
  while (r + 1 < size && idBlock(total, size, r + 1).begin <= id) ++r;
  while (r > 0 && idBlock(total, size, r).begin > id) --r;
  return r;
}

template <int D>
Index globalCount(MPI_Comm comm, const Particles<D>& particles) {
  long long local = static_cast<long long>(particles.size()), total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_LONG_LONG, MPI_SUM, comm);
  return total;
}

template <int D>
Particles<D> emptyLike(const Particles<D>& particles) {
  Particles<D> out;
  for (const Field& f : particles.fields()) {
    const int existing = out.find(f.name);
    if (existing >= 0) {
      const Field& g = out.field(existing);
      if (g.components != f.components || g.kind != f.kind)
        throw std::runtime_error("field " + f.name + " has an unexpected shape or kind");
      out.fields()[existing].unit = f.unit;
    } else {
      out.add(f.name, f.components, f.kind, f.unit);
    }
  }
  // append()/pack() move data field after field in fields() order: the orders must agree.
  for (std::size_t i = 0; i < particles.fields().size(); ++i)
    if (out.fields()[i].name != particles.fields()[i].name)
      throw std::runtime_error("particle fields are not in the standard order (core fields first)");
  return out;
}

namespace {

// A signature of the field list, to check that all ranks hold the same fields.
std::uint64_t fieldSignature(const std::vector<Field>& fields) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](unsigned char c) { h = (h ^ c) * 1099511628211ull; };
  for (const Field& f : fields) {
    for (char c : f.name) mix(static_cast<unsigned char>(c));
    mix(0);
    mix(static_cast<unsigned char>(f.components));
    mix(f.kind == FieldKind::Integer ? 1 : 2);
  }
  return h;
}

int toInt(std::size_t n, const char* what) {
  if (n > static_cast<std::size_t>(INT_MAX))
    throw std::runtime_error(std::string("redistributeById: ") + what +
                             " exceeds MPI's int count; write with more ranks");
  return static_cast<int>(n);
}

}  // namespace

template <int D>
Particles<D> redistributeById(MPI_Comm comm, const Particles<D>& particles, Index total) {
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);

  // Every rank must hold the same fields in the same order.
  unsigned long long sig = fieldSignature(particles.fields()), lo = 0, hi = 0;
  MPI_Allreduce(&sig, &lo, 1, MPI_UNSIGNED_LONG_LONG, MPI_MIN, comm);
  MPI_Allreduce(&sig, &hi, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, comm);
  if (lo != hi) throw std::runtime_error("redistributeById: ranks hold different particle fields");

  Particles<D> out;
  std::vector<std::vector<std::size_t>> which(size);
  std::vector<double> send;
  std::vector<int> send_n(size, 0), recv_n(size, 0);
  h5::agree(comm, [&] {
    out = emptyLike(particles);
    const double* ids = particles.data(particles.id);
    for (std::size_t p = 0; p < particles.size(); ++p) {
      const double id = ids[p];
      if (!(id >= 0 && id < static_cast<double>(total)) || id != std::floor(id))
        throw std::runtime_error("redistributeById: particle id " + std::to_string(id) +
                                 " outside 0.." + std::to_string(total - 1));
      which[idOwner(static_cast<Index>(id), total, size)].push_back(p);
    }
    for (int r = 0; r < size; ++r) send_n[r] = toInt(which[r].size(), "particles per rank");
  });

  const int dpp = particles.doublesPerParticle();
  std::vector<int> send_counts(size), send_displs(size), recv_counts(size), recv_displs(size);
  MPI_Alltoall(send_n.data(), 1, MPI_INT, recv_n.data(), 1, MPI_INT, comm);
  std::size_t send_total = 0, recv_total = 0;
  for (int r = 0; r < size; ++r) {
    send_displs[r] = toInt(send_total, "send buffer");
    send_counts[r] = toInt(static_cast<std::size_t>(send_n[r]) * dpp, "send count");
    send_total += send_counts[r];
    recv_displs[r] = toInt(recv_total, "receive buffer");
    recv_counts[r] = toInt(static_cast<std::size_t>(recv_n[r]) * dpp, "receive count");
    recv_total += recv_counts[r];
  }
  send.reserve(send_total);
  for (int r = 0; r < size; ++r) particles.pack(which[r], send);
  which.clear();
  std::vector<double> recv(recv_total);
  MPI_Alltoallv(send.data(), send_counts.data(), send_displs.data(), MPI_DOUBLE, recv.data(),
                recv_counts.data(), recv_displs.data(), MPI_DOUBLE, comm);
  std::vector<double>().swap(send);

  h5::agree(comm, [&] {
    std::size_t n = 0;
    for (int r = 0; r < size; ++r) n += recv_n[r];
    out.resize(0);
    for (auto& f : out.fields()) f.values.reserve(n * f.components);
    for (int r = 0; r < size; ++r) out.append(recv.data() + recv_displs[r], recv_n[r]);
    std::vector<double>().swap(recv);

    const double* ids = out.data(out.id);
    std::vector<std::size_t> order(out.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [ids](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    out.permute(order);

    const IdBlock block = idBlock(total, size, rank);
    ids = out.data(out.id);
    if (static_cast<Index>(out.size()) != block.size())
      throw std::runtime_error("redistributeById: ids are not unique and dense: rank " +
                               std::to_string(rank) + " owns ids " + std::to_string(block.begin) +
                               ".." + std::to_string(block.end - 1) + " but received " +
                               std::to_string(out.size()) + " particles");
    for (std::size_t q = 0; q < out.size(); ++q)
      if (static_cast<Index>(ids[q]) != block.begin + static_cast<Index>(q))
        throw std::runtime_error("redistributeById: ids are not unique and dense (id " +
                                 std::to_string(static_cast<Index>(ids[q])) + " repeated or " +
                                 std::to_string(block.begin + static_cast<Index>(q)) + " missing)");
  });
  return out;
}

template Index globalCount<2>(MPI_Comm, const Particles<2>&);
template Index globalCount<3>(MPI_Comm, const Particles<3>&);
template Particles<2> emptyLike<2>(const Particles<2>&);
template Particles<3> emptyLike<3>(const Particles<3>&);
template Particles<2> redistributeById<2>(MPI_Comm, const Particles<2>&, Index);
template Particles<3> redistributeById<3>(MPI_Comm, const Particles<3>&, Index);

}  // namespace caldera
