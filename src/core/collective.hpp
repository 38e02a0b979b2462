// Agreement on failure before a collective call: a rank that throws while the others go on into
// MPI_Alltoall (or any collective) would leave them waiting for ever. The rank-local part of a
// collective section runs inside agreeOnFailure; one MPI_Allreduce then tells every rank whether
// any failed, and every rank throws the same error.
#pragma once
#include "core/error.hpp"
#include "core/petsc_check.hpp"

#include <mpi.h>

#include <chrono>
#include <climits>
#include <exception>
#include <functional>
#include <string>
#include <thread>

namespace caldera {

// What agreeOnFailure throws is every rank's error, thrown in step: the exception carries this
// mark (Agreed<InputError> is still an InputError), so that main may agree on the exit code
// without waiting for ranks that cannot come (agreeOnExit below).
struct AgreedFailure {
  virtual ~AgreedFailure() = default;
};
template <class E>
struct Agreed : E, AgreedFailure {
  using E::E;
};
inline bool everyRankThrew(const std::exception& e) { return dynamic_cast<const AgreedFailure*>(&e) != nullptr; }

// Rank source's text, on every rank of comm. Collective.
inline void broadcast(MPI_Comm comm, int source, std::string& text) {
  int len = static_cast<int>(text.size());
  CALDERA_MPI(MPI_Bcast(&len, 1, MPI_INT, source, comm));
  text.resize(static_cast<std::size_t>(len));
  CALDERA_MPI(MPI_Bcast(text.data(), len, MPI_CHAR, source, comm));
}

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
  broadcast(comm, source, message);
  if (worst == 3) throw Agreed<InputError>(message);
  if (worst == 2) throw Agreed<NumericalError>(message);
  throw Agreed<std::runtime_error>(message);
}

// The gravity of an exit code (core/error.hpp) when the ranks' codes differ: a failure outranks a
// stop by a signal, and bad input outranks numerical trouble outranks any other failure (the order
// of agreeOnFailure). An unknown code counts as a failure.
inline int exitGravity(int code) {
  switch (code) {
    case kExitOk: return 0;
    case kExitStopped: return 1;
    case kExitNumerical: return 3;
    case kExitBadInput: return 4;
    default: return 2;
  }
}

struct ExitAgreement {
  int code = kExitOk;   // the exit code of every rank
  int source = 0;       // the lowest rank with the gravest code: the one whose message is printed
  std::string message;  // that rank's message (empty when every rank is fine)
};

// Every rank's exit code, agreed before MPI_Finalize: the gravest of the ranks' codes, with the
// message of the lowest rank holding it, so that one rank's failure (a write to its own standard
// output, a PETSc option only its command line holds) is every rank's exit code.
//
// comm must be a communicator on which no other collective call can be pending: a duplicate of
// MPI_COMM_WORLD made for this alone (a rank waiting here must not meet a collective that a rank
// blocked elsewhere waits in). `everyRank`: this rank's outcome is known to all (it finished, or
// its error came out of agreeOnFailure), so it waits for the others as long as they take. A rank
// whose failure may be its own waits at most graceSeconds: if some rank has not come by then, it
// may be blocked in a collective call this rank left, and agreement is impossible; abandon() is
// called (to print the message) and MPI_Abort(MPI_COMM_WORLD, code) ends every rank with the code.
inline ExitAgreement agreeOnExit(MPI_Comm comm, int code, const std::string& message, bool everyRank,
                                 double graceSeconds, const std::function<void()>& abandon) {
  int rank = 0, size = 1;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  // One reduction for both: the gravest code, then the lowest rank among those with it.
  const long mine = static_cast<long>(exitGravity(code)) * size + (size - 1 - rank);
  long worst = 0;
  MPI_Request request = MPI_REQUEST_NULL;
  CALDERA_MPI(MPI_Iallreduce(&mine, &worst, 1, MPI_LONG, MPI_MAX, comm, &request));
  if (everyRank) {
    CALDERA_MPI(MPI_Wait(&request, MPI_STATUS_IGNORE));
  } else {
    const auto start = std::chrono::steady_clock::now();
    for (int done = 0;;) {
      CALDERA_MPI(MPI_Test(&request, &done, MPI_STATUS_IGNORE));
      if (done) break;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > graceSeconds) {
        abandon();
        MPI_Abort(MPI_COMM_WORLD, code);  // does not return
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  ExitAgreement a;
  if (worst < size) return a;  // gravity 0 everywhere: every rank is fine
  a.source = size - 1 - static_cast<int>(worst % size);
  a.code = code;
  a.message = message;
  CALDERA_MPI(MPI_Bcast(&a.code, 1, MPI_INT, a.source, comm));
  broadcast(comm, a.source, a.message);
  return a;
}

}  // namespace caldera
