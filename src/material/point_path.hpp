// caldera-point path: drive one material point along a deformation path the way the simulation
// does (F_{n+1} = ΔF F_n, then the return mapping), and record the stress history.
#pragma once
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "material/drucker_prager.hpp"
#include "material/model.hpp"

namespace caldera {

enum class PathKind { Uniaxial, Triaxial, Shear, Table };
PathKind parsePathKind(const std::string& name);  // uniaxial, triaxial, shear, table

struct PathOptions {
  Elasticity elasticity;
  DruckerPrager yield;
  double dt = 0;  // time per step: μ(I) only (its plastic rate), required there
  bool volume_correction = false;  // the point keeps its dilation from step to step (docs/sand.md)
  int dim = 3;
  PathKind path = PathKind::Uniaxial;
  // uniaxial, triaxial: axial compressive log strain -ln F00 at the end; shear: the shear γ
  double max_strain = 0.1;
  int steps = 100;
  double confining_pressure = 0;  // triaxial: lateral Cauchy stress held at -P (P >= 0)
  std::vector<std::vector<double>> table;  // table: total F per row (row-major, dim² entries)
};

// One row of the history; sizes depend on dim (F and tau have dim² entries, row-major).
struct PathRecord {
  int step;
  double strain;           // axial log strain (compression > 0), or γ, or the table row index
  double volumetric;       // ln J
  std::vector<double> F, principal, tau;  // principal: the principal Kirchhoff stresses τ̂
  int kind, iterations;
  double psi;
  std::optional<double> inertial_number, mu;  // μ(I) only: I of the step's projection and μ(I)
  std::optional<double> dilation;              // volume correction only: the stored ln J_P
};

// Throws InputError for an option out of range, among them |max_strain| > maxPathStrain(path).
std::vector<PathRecord> runPath(const PathOptions& options);
// The largest |max_strain| a path's end state represents in double precision: principal log
// stretches up to 300 (uniaxial, triaxial: the log strain itself; shear: γ = 2 sinh 300).
double maxPathStrain(PathKind path);
// Columns as docs/sand.md lists them; with μ(I) also I and mu, with the volume correction dilation.
void writePathCsv(const std::vector<PathRecord>& records, int dim, std::ostream& out);

// Reads rows of dim² numbers (comma separated; '#' comments and a header of column names skipped).
// Numbers are read as strictly as scene files (core/strict_number.hpp): "1.5abc" or "1..0" is an
// InputError naming the line, also on the first line (a header's cells do not start like numbers).
std::vector<std::vector<double>> readDeformationTable(std::istream& in, int dim, const std::string& name);

}  // namespace caldera
