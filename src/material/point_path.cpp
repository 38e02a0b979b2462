#include "material/point_path.hpp"

#include <cmath>
#include <cstdio>
#include <istream>
#include <optional>
#include <ostream>
#include <sstream>

#include "core/error.hpp"
#include "core/strict_number.hpp"
#include "material/return_mapping.hpp"

namespace caldera {

PathKind parsePathKind(const std::string& name) {
  if (name == "uniaxial") return PathKind::Uniaxial;
  if (name == "triaxial") return PathKind::Triaxial;
  if (name == "shear") return PathKind::Shear;
  if (name == "table") return PathKind::Table;
  throw InputError("unknown path '" + name + "' (allowed: uniaxial, triaxial, shear, table)");
}

namespace {

template <int D>
struct PointState {
  Mat<D> F = Mat<D>::Identity();
  double dilation = 0;  // volume correction
  PlasticUpdate<D> last{ReturnCase::Elastic, 0, 0, 0, 0, Mat<D>::Zero(), Vec<D>::Ones()};
};

// F <- project(ΔF F): exactly the simulation's per-step update.
template <int D>
PointState<D> advance(const PathOptions& o, const PointState<D>& s, const Mat<D>& dF) {
  PointState<D> next{dF * s.F, s.dilation, s.last};
  next.last = projectDeformation<D>(o.elasticity, o.yield, next.F, o.dt, o.volume_correction ? &next.dilation : nullptr);
  return next;
}

// Lateral Cauchy stress τ_11 / J.
template <int D>
double lateralStress(const PointState<D>& s) {
  return s.last.tau(1, 1) / s.F.determinant();
}

// The smallest x with g(x) >= -tolerance for a non-decreasing g, by bisection after bracketing
// around 0. Smallest, because the unilateral model is stress free over a whole range of lateral
// stretch when P = 0, and any larger x would open the sample for no reason.
template <class G>
double increasingRoot(G g, double tolerance) {
  double lo = -0.05, hi = 0.05;
  for (int k = 0; g(lo) >= -tolerance && k < 60; ++k) lo *= 2;
  for (int k = 0; g(hi) < -tolerance && k < 60; ++k) hi *= 2;
  if (g(lo) >= -tolerance || g(hi) < -tolerance)
    throw NumericalError("triaxial: no lateral stretch holds the confining pressure");
  while (hi - lo > 1e-15 * (1 + std::abs(hi))) {
    const double x = 0.5 * (lo + hi);
    (g(x) < -tolerance ? lo : hi) = x;
  }
  return hi;
}

// ΔF = diag(axial, lateral, lateral)
template <int D>
Mat<D> axialLateral(double axial, double lateral) {
  Vec<D> d = Vec<D>::Constant(lateral);
  d(0) = axial;
  return d.asDiagonal();
}

template <int D>
PathRecord record(int step, double strain, const PointState<D>& s, const PathOptions& o) {
  const Elasticity& e = o.elasticity;
  PathRecord r;
  r.step = step;
  r.strain = strain;
  r.volumetric = std::log(s.F.determinant());
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) r.F.push_back(s.F(i, j)), r.tau.push_back(s.last.tau(i, j));
  const Svd<D> sv = svd(s.F);
  const Vec<D> tauHat = henckyKirchhoff<D>(e, henckyStrain<D>(sv.sigma));
  for (int i = 0; i < D; ++i) r.principal.push_back(tauHat(i));
  r.kind = int(s.last.kind);
  r.iterations = s.last.iterations;
  r.psi = s.last.psi_projected;
  if (o.yield.mu_of_I) {
    r.inertial_number = s.last.inertial_number;
    r.mu = o.yield.mu_of_I->mu(s.last.inertial_number);
  }
  if (o.volume_correction) r.dilation = s.dilation;
  return r;
}

template <int D>
std::vector<PathRecord> run(const PathOptions& o) {
  std::vector<PathRecord> out;
  PointState<D> s;
  out.push_back(record<D>(0, 0.0, s, o));
  const double P = o.confining_pressure, tol = 1e-12 * (o.elasticity.mu + o.elasticity.lambda + P);
  if (o.path == PathKind::Triaxial && P > 0) {  // isotropic consolidation to -P first (step 0)
    const double x = increasingRoot(
        [&](double x) {
          return lateralStress(advance<D>(o, PointState<D>{}, std::exp(x) * Mat<D>::Identity())) + P;
        },
        tol);
    s = advance<D>(o, s, std::exp(x) * Mat<D>::Identity());
    out.back() = record<D>(0, 0.0, s, o);
  }
  if (o.path == PathKind::Table) {
    Mat<D> previous = Mat<D>::Identity();
    for (std::size_t k = 0; k < o.table.size(); ++k) {
      Mat<D> target;
      for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j) target(i, j) = o.table[k][i * D + j];
      if (!(target.determinant() > 0))
        throw InputError("table row " + std::to_string(k + 1) + ": det F must be > 0");
      s = advance<D>(o, s, Mat<D>(target * previous.inverse()));
      previous = target;
      out.push_back(record<D>(int(k + 1), double(k + 1), s, o));
    }
    return out;
  }
  const double de = o.max_strain / o.steps;
  for (int k = 1; k <= o.steps; ++k) {
    Mat<D> dF = Mat<D>::Identity();
    if (o.path == PathKind::Uniaxial) {
      dF(0, 0) = std::exp(-de);
    } else if (o.path == PathKind::Shear) {
      dF(0, 1) = de;
    } else {  // triaxial: the lateral stretch that keeps the lateral stress at -P
      const double x = increasingRoot(
          [&](double x) { return lateralStress(advance<D>(o, s, axialLateral<D>(std::exp(-de), std::exp(x)))) + P; },
          tol);
      dF = axialLateral<D>(std::exp(-de), std::exp(x));
    }
    s = advance<D>(o, s, dF);
    out.push_back(record<D>(k, k * de, s, o));
  }
  return out;
}

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x + 0.0);  // + 0.0: no "-0"
  return buf;
}

}  // namespace

double maxPathStrain(PathKind path) {
  // Principal log stretches up to kMaxLogStretch: the stretch e^300 ~ 2e130 and its square (the
  // SVD's F^T F) stay finite, as do their inverses. Shear γ stretches by e^asinh(γ/2).
  constexpr double kMaxLogStretch = 300;
  return path == PathKind::Shear ? 2 * std::sinh(kMaxLogStretch) : kMaxLogStretch;
}

std::vector<PathRecord> runPath(const PathOptions& o) {
  validate(o.elasticity, "path");
  if (!isHencky(o.elasticity.model)) throw InputError("path: the return mapping needs a Hencky model");
  if (o.dim != 2 && o.dim != 3) throw InputError("path: dim must be 2 or 3");
  if (o.path != PathKind::Table && o.steps < 1) throw InputError("path: steps must be >= 1");
  const double limit = maxPathStrain(o.path);
  if (!(std::fabs(o.max_strain) <= limit)) {
    std::ostringstream os;
    os << "path: --max-strain " << o.max_strain << " is beyond what the model represents: |strain| <= " << limit
       << (o.path == PathKind::Shear ? " (shear γ" : " (log strain")
       << " whose largest principal stretch is e^300: F^T F stays finite in the SVD)";
    throw InputError(os.str());
  }
  if (!(std::isfinite(o.confining_pressure) && o.confining_pressure >= 0))
    throw InputError("path: confining pressure must be >= 0");
  if (o.yield.mu_of_I && !(std::isfinite(o.dt) && o.dt > 0))
    throw InputError("path: mu_of_I needs the time per step dt > 0");
  if (!o.yield.mu_of_I && o.dt != 0) throw InputError("path: dt is only for mu_of_I (the plastic rate)");
  return o.dim == 2 ? run<2>(o) : run<3>(o);
}

void writePathCsv(const std::vector<PathRecord>& records, int dim, std::ostream& out) {
  out << "step,strain,ln_J";
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) out << ",F" << i << j;
  for (int i = 0; i < dim; ++i) out << ",tau_principal" << i;
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) out << ",tau" << i << j;
  const bool rate = !records.empty() && records.front().inertial_number;
  const bool dilation = !records.empty() && records.front().dilation;
  out << ",case,iterations,psi" << (rate ? ",I,mu" : "") << (dilation ? ",dilation" : "") << "\n";
  for (const PathRecord& r : records) {
    out << r.step << ',' << g17(r.strain) << ',' << g17(r.volumetric);
    for (double v : r.F) out << ',' << g17(v);
    for (double v : r.principal) out << ',' << g17(v);
    for (double v : r.tau) out << ',' << g17(v);
    out << ',' << caseName(ReturnCase(r.kind)) << ',' << r.iterations << ',' << g17(r.psi);
    if (rate) out << ',' << g17(*r.inertial_number) << ',' << g17(*r.mu);
    if (dilation) out << ',' << g17(*r.dilation);
    out << '\n';
  }
}

std::vector<std::vector<double>> readDeformationTable(std::istream& in, int dim, const std::string& name) {
  std::vector<std::vector<double>> rows;
  std::string line;
  int n = 0;
  bool headerAllowed = true;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#')
      continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell, bad;
    bool meantAsNumbers = false;  // a header names its columns; a row that starts like numbers is data
    while (std::getline(ss, cell, ',')) {
      const std::optional<double> v = strictNumber(cell);
      meantAsNumbers = meantAsNumbers || looksNumeric(cell);
      if (v) row.push_back(*v);
      else if (bad.empty()) bad = cell;
    }
    if (!bad.empty()) {
      if (headerAllowed && !meantAsNumbers) {  // a header line before the first row
        headerAllowed = false;
        continue;
      }
      throw InputError(name + ":" + std::to_string(n) + ": '" + bad +
                       "' is not a number (allowed: finite decimals such as 1, -0.5, 2.5e-3; the first line may be "
                       "a header of column names)");
    }
    headerAllowed = false;
    if (int(row.size()) != dim * dim)
      throw InputError(name + ":" + std::to_string(n) + ": expected " + std::to_string(dim * dim) +
                       " entries of F (row-major), got " + std::to_string(row.size()));
    for (double v : row)
      if (!std::isfinite(v)) throw InputError(name + ":" + std::to_string(n) + ": entries must be finite");
    rows.push_back(row);
  }
  if (rows.empty()) throw InputError(name + ": no rows of F");
  return rows;
}

}  // namespace caldera
