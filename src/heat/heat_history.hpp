// What heat carries from one step to the next beyond the particle fields, in a form that does not
// depend on the rank count (nodes by global lattice index), so that a checkpoint can hold it and a
// restart continues the run bit for bit (docs/heat.md, "Restart").
#pragma once
#include "heat/operator_choice.hpp"

#include <cstdint>
#include <vector>

namespace caldera {

struct HeatHistory {
  // The solver (HeatConduction::history / restoreHistory).
  double last_dt = 0;         // the last heat step (BDF2's step ratio)
  bool have_history = false;  // a step was taken: BDF2 may use theta^{n-1}
  OperatorChoice operator_choice;  // heat.operator = auto: the running measurement
  bool nodal = false;         // the nodal state below is valid (an unchanged grid reuses it)
  std::vector<std::int64_t> node;         // global lattice node index, ascending
  std::vector<double> theta, increment;   // per node: FLIP's theta^{n+1} (other effects' changes
                                          // folded in) and BDF2's theta^{n+1} - theta^n
  // The Simulation: couplings and heat's own clock.
  double plastic_heat = 0;    // J added by plastic heating so far
  double heat_lag = 0;        // mechanics time since the last heat solve
  std::int64_t heat_lag_steps = 0;  // mechanics steps since the last heat solve
};

}  // namespace caldera
