// heat.operator = auto's decision (heat/operator_choice.hpp): costs in, choice out. It probes
// each operator once, then takes the cheaper prediction (fixed + per iteration x the last
// iteration count), switches when the predictions cross, and measures the other one again once
// its estimate is OperatorChoice::kMaxAge decisions old.
#include "heat/operator_choice.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace caldera;

namespace {

constexpr int A = OperatorChoice::Assembled, S = OperatorChoice::MatrixFree;

// A rebuilt solve of a bench_heat-like regime: assembly 1 s and 5 ms per iteration against a
// 60 ms shell MatMult. The shell wins below 1 / 0.055 = 18.2 iterations.
void solve(OperatorChoice& c, int iterations) {
  const int op = c.next();
  if (op == A) c.record(A, 1.0, 0.005, iterations);
  else c.record(S, 0.0, 0.060, iterations);
}

TEST(HeatOperatorChoice, ProbesBothThenTakesTheCheaperPrediction) {
  OperatorChoice c;
  EXPECT_EQ(c.next(), A);
  c.record(A, 1.0, 0.005, 2);
  EXPECT_EQ(c.next(), S);
  c.record(S, 0.0, 0.060, 2);
  EXPECT_NEAR(c.predicted(A), 1.01, 1e-12);
  EXPECT_NEAR(c.predicted(S), 0.12, 1e-12);
  EXPECT_EQ(c.next(), S);  // 2 iterations: the shell is 8x cheaper
}

TEST(HeatOperatorChoice, SwitchesWhenThePredictionsCross) {
  OperatorChoice c;
  solve(c, 2);
  solve(c, 2);
  EXPECT_EQ(c.next(), S);
  c.record(S, 0.0, 0.060, 18);  // 18 iterations: 1.08 s against 1.09 s, still the shell
  EXPECT_EQ(c.next(), S);
  c.record(S, 0.0, 0.060, 19);  // 19: 1.14 s against 1.095 s
  EXPECT_EQ(c.next(), A);
  c.record(A, 1.0, 0.005, 3);  // few iterations again: back to the shell
  EXPECT_EQ(c.next(), S);
  // A cost change alone (the shell's MatMult got dearer) switches as well.
  c.record(S, 0.0, 0.6, 3);
  EXPECT_EQ(c.next(), A);
}

TEST(HeatOperatorChoice, ReprobesTheOtherOperator) {
  OperatorChoice c;
  solve(c, 2);
  solve(c, 2);
  // The shell stays cheaper; the assembled estimate ages until it is measured again.
  int shellRun = 0;
  while (c.next() == S) {
    c.record(S, 0.0, 0.060, 2);
    ++shellRun;
    ASSERT_LE(shellRun, OperatorChoice::kMaxAge);
  }
  EXPECT_EQ(shellRun, OperatorChoice::kMaxAge - 2);  // decisions 2 .. 15; the probe of A was decision 0
  // The re-probe finds a regime change (a body come to rest: assembly is cheap now) and stays.
  c.record(A, 0.01, 0.005, 2);
  for (int k = 0; k < 3 * OperatorChoice::kMaxAge; ++k) {
    const int op = c.next();
    if (op == A) c.record(A, 0.01, 0.005, 2);
    else c.record(S, 0.0, 0.060, 2);
    // decision 17 + k; the shell was last measured at decision 15
    EXPECT_EQ(op == S, (k + 2) % OperatorChoice::kMaxAge == 0) << "the shell only as the periodic re-probe: " << k;
  }
}

TEST(HeatOperatorChoice, NoEstimateStaysStale) {
  // Iterations sweep across the break-even point and back; at every decision both estimates are
  // younger than kMaxAge, and each operator was chosen while it was the cheaper one.
  OperatorChoice c;
  long age[2] = {0, 0};
  for (int k = 0; k < 400; ++k) {
    const int its = 2 + (k / 40) % 2 * 40;  // 2 or 42 iterations, in runs of 40 solves
    solve(c, its);
    if (k < 2) continue;
    for (int op : {A, S}) {
      age[op] = std::max(age[op], c.decisions - c.cost[op].measuredAt);
      EXPECT_LE(c.decisions - c.cost[op].measuredAt, OperatorChoice::kMaxAge) << k;
    }
    // Once a run is under way, the choice follows the regime (except for the re-probes).
    if (k % 40 >= 2) {
      const int expected = its > 18 ? A : S;
      if (c.next() != expected) {
        EXPECT_EQ(c.decisions - c.cost[expected].measuredAt, 1) << k;
      }
    }
  }
  EXPECT_EQ(age[A], OperatorChoice::kMaxAge);
  EXPECT_EQ(age[S], OperatorChoice::kMaxAge);
}

}  // namespace
