// Agreement on failure before a collective call: a rank that throws while the others go on into
// MPI_Alltoall (or any collective) would leave them waiting for ever. The rank-local part of a
// collective section runs inside agreeOnFailure; one MPI_Allreduce then tells every rank whether
// any failed, and every rank throws the same error.
#pragma once
#include "core/error.hpp"
#include "core/petsc_check.hpp"

#include <mpi.h>

#include <climits>
#include <exception>
#include <functional>
#include <string>

namespace caldera {

// Runs body on every rank; if it threw on any rank, every rank throws: the error of the lowest
// rank among those with the gravest kind (InputError > NumericalError > any other), with its
// message, as that kind. Collective over comm.
inline void agreeOnFailure(MPI_Comm comm, const std::function<void()>& body) {
  int kind = 0;  // 0 ok, 1 failure, 2 numerical error, 3 input error
  std::string message;
  try {
    body();
  } catch (const InputError& e) {
    kind = 3;
    message = e.what();
  } catch (const NumericalError& e) {
    kind = 2;
    message = e.what();
  } catch (const std::exception& e) {
    kind = 1;
    message = e.what();
  }
  int worst = 0;
  CALDERA_MPI(MPI_Allreduce(&kind, &worst, 1, MPI_INT, MPI_MAX, comm));
  if (worst == 0) return;
  int rank = 0;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  int mine = kind == worst ? rank : INT_MAX, source = 0;
  CALDERA_MPI(MPI_Allreduce(&mine, &source, 1, MPI_INT, MPI_MIN, comm));
  int len = static_cast<int>(message.size());
  CALDERA_MPI(MPI_Bcast(&len, 1, MPI_INT, source, comm));
  message.resize(static_cast<std::size_t>(len));
  CALDERA_MPI(MPI_Bcast(message.data(), len, MPI_CHAR, source, comm));
  if (worst == 3) throw InputError(message);
  if (worst == 2) throw NumericalError(message);
  throw std::runtime_error(message);
}

}  // namespace caldera
