// What a Simulation reports: the conserved totals and energies, and the summary after a run.
#include "sim/simulation.hpp"

#include "core/isa.hpp"
#include "core/petsc_check.hpp"
#include "io/output.hpp"
#include "physics/thermomechanics.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace caldera {

template <int D>
Totals Simulation<D>::totals() const {
  const Vec<D>* x = P_.template as<Vec<D>>(P_.x);
  const Vec<D>* v = P_.template as<Vec<D>>(P_.v);
  const double* m = P_.data(P_.mass);
  const double* V0 = P_.data(P_.volume0);
  const std::int64_t* material = P_.integers(P_.material);
  // APIC carries angular momentum in C as well: L_p = m (x x v + s eps:C^T), s = D_p / I.
  const int order = static_cast<int>(scene_.kernel);
  const double s = order == 2 ? scene_.dx * scene_.dx / 4 : order == 3 ? scene_.dx * scene_.dx / 3 : 0;
  double local[12] = {0};
  for (std::size_t p = 0; p < P_.size(); ++p) {
    Eigen::Vector3d x3 = Eigen::Vector3d::Zero(), v3 = Eigen::Vector3d::Zero();
    x3.head<D>() = x[p];
    v3.head<D>() = v[p];
    Eigen::Vector3d L = m[p] * x3.cross(v3);
    if (fields_.mechanics) {
      const Mat<D>& C = P_.template as<Mat<D>>(fields_.mechanics->C)[p];
      if constexpr (D == 2) {
        L[2] += m[p] * s * (C(1, 0) - C(0, 1));
      } else {
        L[0] += m[p] * s * (C(2, 1) - C(1, 2));
        L[1] += m[p] * s * (C(0, 2) - C(2, 0));
        L[2] += m[p] * s * (C(1, 0) - C(0, 1));
      }
      local[10] += V0[p] * energyDensity<D>(materials_[static_cast<int>(material[p])].elasticity,
                                            P_.template as<Mat<D>>(fields_.mechanics->F)[p]);
    }
    local[0] += m[p];
    for (int a = 0; a < 3; ++a) {
      local[1 + a] += m[p] * v3[a];
      local[4 + a] += L[a];
    }
    if (fields_.phase) local[11] += P_.data(fields_.phase->latent_heat)[p];
    local[7] += 0.5 * m[p] * v[p].squaredNorm();
    local[8] -= m[p] * gravity_.dot(x[p]);
    local[9] += 1;
  }
  double global[12];
  CALDERA_MPI(MPI_Allreduce(local, global, 12, MPI_DOUBLE, MPI_SUM, comm_));
  Totals t;
  t.mass = global[0];
  t.momentum = Eigen::Vector3d(global[1], global[2], global[3]);
  t.angular_momentum = Eigen::Vector3d(global[4], global[5], global[6]);
  t.kinetic = global[7];
  t.potential = global[8];
  t.particles = static_cast<Index>(std::llround(global[9]));
  t.elastic = global[10];
  t.latent = global[11];
  if (heat_) t.thermal = heat_->thermalEnergy() + t.latent;
  return t;
}

template <int D>
std::string Simulation<D>::energyLine(const Totals& t) const {
  std::ostringstream os;
  os << std::setprecision(4) << "kinetic " << t.kinetic;
  if (fields_.mechanics) os << ", elastic " << t.elastic;
  if (scene_.has(Effect::Gravity)) os << ", potential " << t.potential;
  if (heat_) os << ", thermal " << t.thermal;
  return os.str();
}

template <int D>
std::string Simulation<D>::summary() const {
  double local[static_cast<int>(Stage::Count)], worst[static_cast<int>(Stage::Count)];
  for (int s = 0; s < static_cast<int>(Stage::Count); ++s) local[s] = timers_.seconds(static_cast<Stage>(s));
  CALDERA_MPI(MPI_Allreduce(local, worst, static_cast<int>(Stage::Count), MPI_DOUBLE, MPI_MAX, comm_));
  long ps = particleSteps_, totalPs = 0;
  CALDERA_MPI(MPI_Allreduce(&ps, &totalPs, 1, MPI_LONG, MPI_SUM, comm_));
  double total = 0;
  for (double s : worst) total += s;
  std::ostringstream os;
  os << "\nstage        seconds   share  (max over ranks)\n";
  for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
    os << std::left << std::setw(12) << stageName(static_cast<Stage>(s)) << std::right << std::fixed
       << std::setprecision(3) << std::setw(8) << worst[s] << std::setw(7) << std::setprecision(1)
       << (total > 0 ? 100 * worst[s] / total : 0) << "%"
       << (timers_.timedIn(static_cast<Stage>(s)) != static_cast<Stage>(s)
               ? std::string("  (in ") + stageName(timers_.timedIn(static_cast<Stage>(s))) + ")"
               : std::string())
       << "\n";
  const double stepSeconds = total - worst[static_cast<int>(Stage::Output)];
  // This run's counts (its timers and particle-steps start at its set-up), and a restart's total.
  os << std::defaultfloat << std::setprecision(4) << "steps " << step_ - runStartStep_ << ", particle-steps " << totalPs
     << ", particle-steps/s " << (stepSeconds > 0 ? totalPs / stepSeconds : 0) << " (" << size_ << " rank(s), "
     << isaName(activeIsa()) << " kernels)";
  if (runStartStep_ > 0) os << "; this run, restarted at step " << runStartStep_ << " (" << step_ << " since t = 0)";
  os << "\n";
  if (heat_) {
    os << "heat: " << heatSolves_ << " solves";
    if (fields_.mechanics)
      os << " (" << (scene_.heat.dt > 0 ? "heat.dt " + std::to_string(scene_.heat.dt) + " s"
                                        : "every " + std::to_string(heatEvery_) + " mechanics steps")
         << ")";
    os << ", operator " << heat_->operatorSummary() << "\n";
  }
  if (const NewtonReport* n = newton()) {
    const double solves = std::max<long>(n->solves, 1);
    os << "implicit: " << n->solves << " solves (" << hessianFormName(scene_.hessian) << " Hessian), Newton "
       << n->newton << " (" << n->newton / solves << " per step), Krylov " << n->krylov << " (" << n->krylov / solves
       << " per step), " << n->retries << " retries; Hessian " << worst[static_cast<int>(Stage::Hessian)]
       << " s, preconditioner " << worst[static_cast<int>(Stage::Preconditioner)] << " s\n";
  }
  if (writer_) os << "output: " << writer_->xdmfPath() << " (open in ParaView)\n";
  return os.str();
}

template Totals Simulation<2>::totals() const;
template Totals Simulation<3>::totals() const;
template std::string Simulation<2>::energyLine(const Totals&) const;
template std::string Simulation<3>::energyLine(const Totals&) const;
template std::string Simulation<2>::summary() const;
template std::string Simulation<3>::summary() const;

}  // namespace caldera
