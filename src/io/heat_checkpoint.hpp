// Heat's part of a checkpoint: the group /heat with the solver's step-to-step state and the
// couplings' totals (heat/heat_history.hpp). Format: docs/output.md, "Checkpoints".
#pragma once
#include "heat/heat_history.hpp"

#include <hdf5.h>
#include <mpi.h>

#include <string>

namespace caldera {

// Collective. `h` holds the nodes on rank 0 (as HeatConduction::history() gathers them) and the
// same scalars on every rank.
void writeHeatHistory(MPI_Comm comm, hid_t file, const std::string& path, const HeatHistory& h);
// Collective; every rank receives every node. Throws InputError naming the path when the group
// or one of its parts is missing or inconsistent.
HeatHistory readHeatHistory(MPI_Comm comm, hid_t file, const std::string& path);

}  // namespace caldera
