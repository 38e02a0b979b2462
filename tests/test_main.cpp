// GoogleTest main for Caldera: PETSc initialised once; a failure on any rank fails the test on
// every rank; ranks above 0 print only their failures; all ranks agree on one exit code.
#include <gtest/gtest.h>
#include <petscsys.h>

namespace {

// Runs after each test on every rank: an assertion that failed on one rank fails it everywhere.
class AgreeOnFailure : public testing::EmptyTestEventListener {
  void OnTestEnd(const testing::TestInfo& info) override {
    int failed = info.result()->Failed() ? 1 : 0, any = 0;
    MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
    if (any && !failed) ADD_FAILURE() << "failed on another rank";
  }
};

// Forwards only failures (ranks > 0 stay quiet otherwise).
class FailuresOnly : public testing::EmptyTestEventListener {
 public:
  FailuresOnly(testing::TestEventListener* inner, int rank) : inner_(inner), rank_(rank) {}
  ~FailuresOnly() override { delete inner_; }
  void OnTestPartResult(const testing::TestPartResult& r) override {
    if (r.failed()) {
      fprintf(stderr, "[rank %d] %s:%d: %s\n", rank_, r.file_name() ? r.file_name() : "?",
              r.line_number(), r.summary());
    }
  }

 private:
  testing::TestEventListener* inner_;
  int rank_;
};

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  auto& listeners = testing::UnitTest::GetInstance()->listeners();
  if (rank > 0) {
    auto* printer = listeners.Release(listeners.default_result_printer());
    listeners.Append(new FailuresOnly(printer, rank));
  }
  listeners.Append(new AgreeOnFailure);
  int failed = RUN_ALL_TESTS() ? 1 : 0, any = 0;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
  PetscCall(PetscFinalize());
  return any;
}
