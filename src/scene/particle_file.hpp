// Particle files (bodies of shape `file`): CSV with a header line naming the columns, read
// strictly so that a typo or a damaged value stops the program (docs/scene.md, "bodies").
// The scene reader validates a file when it loads the scene (caldera check sees every error);
// seeding reads it again for the values.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace caldera {

struct ParticleRow {
  int line = 0;                     // 1-based line in the file
  std::vector<double> x, v;         // v is empty when the file has no velocity columns
  std::optional<double> temperature, mass, volume;
};

struct ParticleFile {
  std::vector<std::string> columns;  // as in the header
  std::vector<ParticleRow> rows;
  bool has(const std::string& column) const;
};

// The columns a file may have in `dimension`: x, y[, z], vx, vy[, vz], temperature, mass, volume.
std::vector<std::string> particleFileColumns(int dimension);

// Reads `path`. Throws InputError "path:line: ..." for: an unreadable or empty file, no data rows,
// an unknown or repeated column (naming the allowed ones), missing x, y[, z], velocity columns not
// all given, a row with the wrong number of values, a value that is not a finite decimal number
// (no nan, inf, trailing characters), temperature < 0, mass <= 0, volume <= 0, and a position
// outside the box [lower, upper].
ParticleFile readParticleFile(const std::string& path, int dimension, const std::vector<double>& lower,
                              const std::vector<double>& upper);

}  // namespace caldera
