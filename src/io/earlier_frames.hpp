// Output folders never mix two runs: a `caldera run` into a folder that holds frames of an earlier
// run refuses (exit 2) unless told to overwrite, and then removes that run's files first, so the
// folder and its XDMF index hold the new run alone. A restart continues its own frames and does
// not come here. docs/output.md, "Files".
#pragma once
#include <mpi.h>

#include <string>
#include <vector>

namespace caldera {

// The files of an earlier run in `directory`, sorted: frame_NNNNN.h5 (5 digits or more), their
// .tmp, particles.xdmf(.tmp) and checkpoint.h5(.tmp). Nothing else is ever touched. Empty when the
// folder does not exist or holds no frame.
std::vector<std::string> earlierRunFiles(const std::string& directory);

// Collective. With frames of an earlier run in `directory`: overwrite false throws InputError on
// every rank (naming the folder, its frames, the scene file, the key output.directory and the
// option --overwrite); overwrite true removes earlierRunFiles (rank 0) and returns their number.
// `remove` false only counts them (what `caldera check --overwrite` reports).
std::size_t clearEarlierRun(MPI_Comm comm, const std::string& directory, const std::string& scene_file,
                            bool overwrite, bool remove = true);

}  // namespace caldera
