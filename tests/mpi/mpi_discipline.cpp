// MPI discipline on 2 ranks: a Simulation works on its own duplicate of the caller's communicator
// with MPI_ERRORS_RETURN, so a failing MPI call becomes an exception naming MPI's error; an error
// on one rank before a collective (agreeOnFailure, migrate) is every rank's error, so no rank is
// left waiting (a hang here runs into the test's ctest timeout).
#include "core/collective.hpp"
#include "core/communicator.hpp"
#include "core/error.hpp"
#include "parallel/migration.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <mpi.h>
#include <petscsys.h>

#include <string>

namespace caldera {
namespace {

int rankOf(MPI_Comm c) {
  int r;
  MPI_Comm_rank(c, &r);
  return r;
}

TEST(MpiDiscipline, SimulationRunsOnItsOwnCommunicatorThatReturnsErrors) {
  const Scene s = parseScene("dimension: 2\ndomain: {lower: [0, 0], upper: [1, 1], dx: 0.1}\ntime: {end: 1}\n"
                             "effects: [mechanics]\nmaterials: [{name: m, model: fixed_corotated, density: 1, mu: 1, "
                             "lambda: 1}]\nbodies: [{shape: box, lower: [0.3, 0.3], upper: [0.6, 0.6], material: m}]\n"
                             "output: {write: false}\n",
                             "comm.yaml");
  Simulation<2> sim(PETSC_COMM_WORLD, s);
  int same = MPI_UNEQUAL;
  ASSERT_EQ(MPI_Comm_compare(sim.comm(), PETSC_COMM_WORLD, &same), MPI_SUCCESS);
  EXPECT_EQ(same, MPI_CONGRUENT);  // the same ranks, but another context: tags cannot meet
  MPI_Errhandler handler;
  ASSERT_EQ(MPI_Comm_get_errhandler(sim.comm(), &handler), MPI_SUCCESS);
  EXPECT_EQ(handler, MPI_ERRORS_RETURN);
  MPI_Errhandler_free(&handler);
  sim.step(sim.stableTimeStep());  // it works on it
}

TEST(MpiDiscipline, AFailingCallThrowsWithMpisMessage) {
  Communicator comm(PETSC_COMM_WORLD);
  int size = 0;
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  double x = 1;
  try {
    CALDERA_MPI(MPI_Send(&x, 1, MPI_DOUBLE, size, 0, comm));  // no such rank: an error code, returned
    ADD_FAILURE() << "a send to rank " << size << " of " << size << " did not fail";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("MPI error in MPI_Send"), std::string::npos) << what;
    EXPECT_NE(what.find("MPI_ERR"), std::string::npos) << what;  // MPI's own text (MPI_Error_string)
  }
}

TEST(MpiDiscipline, ARankLocalErrorIsEveryRanksError) {
  const int rank = rankOf(PETSC_COMM_WORLD);
  try {
    agreeOnFailure(PETSC_COMM_WORLD, [&] {
      if (rank == 1) throw InputError("only rank 1 saw this");
    });
    ADD_FAILURE() << "no rank threw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "only rank 1 saw this");
  }
  // The gravest kind wins, from the lowest rank that had it.
  try {
    agreeOnFailure(PETSC_COMM_WORLD, [&] {
      if (rank == 0) throw std::runtime_error("rank 0");
      throw NumericalError("rank 1");
    });
    ADD_FAILURE() << "no rank threw";
  } catch (const NumericalError& e) {
    EXPECT_EQ(std::string(e.what()), "rank 1");
  }
  EXPECT_NO_THROW(agreeOnFailure(PETSC_COMM_WORLD, [] {}));
}

TEST(MpiDiscipline, WhatAgreeOnFailureThrowsIsMarkedAsEveryRanks) {
  const int rank = rankOf(PETSC_COMM_WORLD);
  try {
    agreeOnFailure(PETSC_COMM_WORLD, [&] {
      if (rank == 0) throw InputError("rank 0");
    });
    ADD_FAILURE() << "no rank threw";
  } catch (const InputError& e) {
    EXPECT_TRUE(everyRankThrew(e));
  }
  EXPECT_FALSE(everyRankThrew(InputError("one rank's")));
}

// The exit agreement of apps/caldera.cpp: the gravest code of all ranks (2 > 3 > 1 > 4 > 0), with
// the message of the lowest rank holding it. On 1 rank, each rank's own.
TEST(MpiDiscipline, TheExitCodeIsTheGravestOfAllRanks) {
  Communicator comm(PETSC_COMM_WORLD);
  const int rank = rankOf(comm);
  int size = 1;
  CALDERA_MPI(MPI_Comm_size(comm, &size));
  const auto agree = [&](int mine, const std::string& what, bool everyRank) {
    return agreeOnExit(comm, mine, what, everyRank, 60, [] { ADD_FAILURE() << "abandoned"; });
  };
  ExitAgreement a = agree(kExitOk, "", true);
  EXPECT_EQ(a.code, kExitOk);
  EXPECT_EQ(a.message, "");
  // Rank 1 alone fails, after the last collective call: rank 0 gets its code and its message.
  a = agree(rank == 1 ? kExitFailure : kExitOk, rank == 1 ? "rank 1's stdout" : "", rank != 1);
  EXPECT_EQ(a.code, size > 1 ? kExitFailure : kExitOk);
  EXPECT_EQ(a.source, size > 1 ? 1 : 0);
  EXPECT_EQ(a.message, size > 1 ? "rank 1's stdout" : "");
  // Bad input outranks numerical trouble, which outranks a stop by a signal.
  a = agree(rank == 0 ? kExitStopped : kExitNumerical, "r" + std::to_string(rank), true);
  EXPECT_EQ(a.code, size > 1 ? kExitNumerical : kExitStopped);
  a = agree(rank == 0 ? kExitNumerical : kExitBadInput, "r" + std::to_string(rank), false);
  EXPECT_EQ(a.code, size > 1 ? kExitBadInput : kExitNumerical);
  EXPECT_EQ(a.message, size > 1 ? "r1" : "r0");
  a = agree(kExitBadInput, "r" + std::to_string(rank), true);  // the lowest rank's message
  EXPECT_EQ(a.source, 0);
  EXPECT_EQ(a.message, "r0");
}

TEST(MpiDiscipline, AMigrationToNoRankFailsOnEveryRankBeforeTheExchange) {
  const int rank = rankOf(PETSC_COMM_WORLD);
  Particles<2> P;
  P.resize(4);
  for (std::size_t p = 0; p < 4; ++p) P.integers(P.id)[p] = std::int64_t(4 * rank + p);
  std::vector<int> to = {0, 1, 0, 1};
  if (rank == 1) to[2] = 7;  // one rank only asks for a rank that does not exist
  EXPECT_THROW(migrate(PETSC_COMM_WORLD, P, to), std::runtime_error);
  EXPECT_EQ(P.size(), 4u);  // nothing moved
  // Both ranks are still in step: a good migration goes through.
  to[2] = 0;
  const MigrationReport r = migrate(PETSC_COMM_WORLD, P, to);
  EXPECT_EQ(r.sent, 2u);
  EXPECT_EQ(P.size(), 4u);
}

}  // namespace
}  // namespace caldera
