// heat.operator = auto (docs/heat.md, "Operator per solve"): which operator a solve that builds
// its operator uses, from a running measurement of what each one cost. Pure: costs in, choice out;
// the caller measures (maxed over ranks, so every rank decides alike) and checkpoints it.
#pragma once
#include <initializer_list>

namespace caldera {

struct OperatorChoice {
  enum Operator { Assembled = 0, MatrixFree = 1 };
  // One operator's last measured solve: the part paid once per build (the matrix's assembly, or the
  // shell's set-up, with the preconditioner's) and the part paid per KSP iteration (MatMult, PC).
  struct Cost {
    double fixed = 0, perIteration = 0;
    long measuredAt = -1;  // the decision it was measured at; -1: never
  };
  Cost cost[2];
  long decisions = 0;      // solves decided (and recorded) so far
  int lastIterations = 0;  // the last solve's KSP iterations: the next one's are predicted alike
  // An estimate this many decisions old is measured again, so that a change of regime (a body
  // coming to rest, many more iterations) can switch back.
  static constexpr long kMaxAge = 16;

  double predicted(int op) const { return cost[op].fixed + cost[op].perIteration * lastIterations; }

  // The operator of the next solve: each once first (assembled, then matrix-free), then the cheaper
  // prediction, unless the other one's estimate has grown kMaxAge decisions old.
  int next() const {
    for (int op : {Assembled, MatrixFree})
      if (cost[op].measuredAt < 0) return op;
    const int cheaper = predicted(MatrixFree) < predicted(Assembled) ? MatrixFree : Assembled;
    const int other = 1 - cheaper;
    return decisions - cost[other].measuredAt >= kMaxAge ? other : cheaper;
  }

  // What the solve that next() chose cost.
  void record(int op, double fixed, double perIteration, int iterations) {
    cost[op] = {fixed, perIteration, decisions};
    lastIterations = iterations;
    ++decisions;
  }
};

}  // namespace caldera
