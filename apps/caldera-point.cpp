// caldera-point: the single material point driver. It runs the same kernels as the simulation
// (src/material/) on a prescribed deformation path, or on a stream of principal stretches.
//
//   caldera-point path --model M --dim D --mu MU --lambda LAMBDA
//                      (--friction-angle-deg PHI [--friction-match MATCH] | --alpha A |
//                       --friction-law mu_of_I --mu-s MS --mu-2 M2 --I-0 I0 --grain-diameter D --grain-density RHO --dt DT)
//                      [--volume-correction true|false]
//                      --path uniaxial|triaxial|shear|table [--confining-pressure P] [--table F.csv]
//                      [--steps N] [--max-strain E] [--output out.csv]
//   caldera-point batch [--benchmark N]      JSON lines on stdin -> JSON lines on stdout
//   caldera-point --version                  the version and the git commit of the build
//
// Exit codes: 0 ok, 2 bad input (a bad option, or any bad batch line), 3 numerical failure.
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <time.h>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/strict_number.hpp"
#include "material/elasticity.hpp"
#include "material/point_batch.hpp"
#include "material/point_path.hpp"
#include "material/random_rotation.hpp"
#include "material/return_mapping.hpp"
#include "version.hpp"

using namespace caldera;

namespace {

std::string usage() {
  return "usage:\n"
    "  caldera-point path --model " + henckyModelNames("|") + " --dim 2|3 --mu MU --lambda LAMBDA\n"
    "                     (--friction-angle-deg PHI [--friction-match plane_strain|compression (2D),\n"
    "                      compression|extension|inscribed (3D)] | --alpha A |\n"
    "                      --friction-law mu_of_I --mu-s MU_S --mu-2 MU_2 --I-0 I0 --grain-diameter D\n"
    "                      --grain-density RHO_S --dt DT) [--volume-correction true|false]\n"
    "                     --path uniaxial|triaxial|shear|table\n"
    "                     [--confining-pressure P] [--table F.csv] [--steps N] [--max-strain E] [--output out.csv]\n"
    "  caldera-point batch [--benchmark N]\n";
}

// --key value pairs, each key at most once, only keys from the allowed list.
std::map<std::string, std::string> parseOptions(int argc, char** argv, const std::vector<std::string>& allowed) {
  std::map<std::string, std::string> opts;
  for (int i = 2; i < argc; ++i) {
    const std::string key = argv[i];
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError("unknown option '" + key + "' (allowed: " + list + ")");
    }
    if (i + 1 >= argc) throw InputError("option " + key + " needs a value");
    if (!opts.emplace(key, argv[++i]).second) throw InputError("option " + key + " given twice");
  }
  return opts;
}

double toDouble(const std::string& key, const std::string& s) {
  const std::optional<double> v = strictNumber(s);  // as scene files: no "1.5abc", inf, nan or hex
  if (!v) throw InputError("option " + key + " needs a finite decimal number (such as 2, -0.5, 1e-3), got '" + s + "'");
  return *v;
}

int toInt(const std::string& key, const std::string& s) {
  const double v = toDouble(key, s);
  if (v != std::floor(v) || v < 1 || v > 1e9) throw InputError("option " + key + " needs a positive integer, got '" + s + "'");
  return int(v);
}

std::string required(const std::map<std::string, std::string>& o, const std::string& key, const std::string& allowed) {
  auto it = o.find(key);
  if (it == o.end()) throw InputError("missing option " + key + " (" + allowed + ")");
  return it->second;
}

// The friction options: a friction angle (and match), alpha, or mu_of_I with its five parameters.
DruckerPrager pathFriction(const std::map<std::string, std::string>& o, int dim) {
  const std::string law = o.count("--friction-law") ? o.at("--friction-law") : "constant";
  static const char* kRate[] = {"--mu-s", "--mu-2", "--I-0", "--grain-diameter", "--grain-density"};
  if (law == "mu_of_I") {
    for (const char* k : {"--friction-angle-deg", "--friction-match", "--alpha"})
      if (o.count(k)) throw InputError(std::string("option ") + k + " does not apply with --friction-law mu_of_I");
    double v[5];
    for (int i = 0; i < 5; ++i) v[i] = toDouble(kRate[i], required(o, kRate[i], "mu_of_I needs it"));
    return DruckerPrager::fromMuOfI(MuOfI{{v[0], v[1], v[2], v[3], v[4]}}, dim);
  }
  if (law != "constant") throw InputError("option --friction-law must be constant or mu_of_I, got '" + law + "'");
  for (const char* k : kRate)
    if (o.count(k)) throw InputError(std::string("option ") + k + " is only for --friction-law mu_of_I");
  const bool angle = o.count("--friction-angle-deg"), alpha = o.count("--alpha");
  if (angle == alpha) throw InputError("give exactly one of --friction-angle-deg (in [0, 90)) and --alpha (>= 0), or --friction-law mu_of_I");
  if (o.count("--friction-match") && !angle) throw InputError("option --friction-match needs --friction-angle-deg");
  const FrictionMatch match =
      o.count("--friction-match") ? parseFrictionMatch(o.at("--friction-match"), dim) : defaultFrictionMatch(dim);
  return angle ? DruckerPrager::fromFrictionAngle(toDouble("--friction-angle-deg", o.at("--friction-angle-deg")), match)
               : DruckerPrager::fromAlpha(toDouble("--alpha", o.at("--alpha")));
}

int runPathMode(int argc, char** argv) {
  const auto o = parseOptions(argc, argv,
                              {"--model", "--dim", "--mu", "--lambda", "--friction-angle-deg", "--friction-match", "--alpha",
                               "--friction-law", "--mu-s", "--mu-2", "--I-0", "--grain-diameter", "--grain-density", "--dt",
                               "--volume-correction", "--path",
                               "--confining-pressure", "--table", "--steps", "--max-strain", "--output"});
  PathOptions p;
  p.elasticity.model = parseHenckyModel(required(o, "--model", henckyModelNames(", ")));
  const std::string dim = required(o, "--dim", "2 or 3");
  if (dim != "2" && dim != "3") throw InputError("option --dim must be 2 or 3, got '" + dim + "'");
  p.dim = std::stoi(dim);
  p.elasticity.mu = toDouble("--mu", required(o, "--mu", "shear modulus > 0"));
  p.elasticity.lambda = toDouble("--lambda", required(o, "--lambda", "Lame lambda >= 0"));
  validate(p.elasticity, "--mu/--lambda");
  p.yield = pathFriction(o, p.dim);
  if (o.count("--dt")) {
    if (!p.yield.mu_of_I) throw InputError("option --dt is only for --friction-law mu_of_I (the plastic rate)");
    p.dt = toDouble("--dt", o.at("--dt"));
    if (!(std::isfinite(p.dt) && p.dt > 0)) throw InputError("option --dt must be > 0");
  } else if (p.yield.mu_of_I) {
    throw InputError("missing option --dt (the time per step, > 0; mu_of_I needs it for the plastic rate)");
  }
  if (o.count("--volume-correction")) {
    const std::string v = o.at("--volume-correction");
    if (v != "true" && v != "false") throw InputError("option --volume-correction must be true or false, got '" + v + "'");
    p.volume_correction = v == "true";
  }
  p.path = parsePathKind(required(o, "--path", "uniaxial, triaxial, shear, table"));
  if (o.count("--confining-pressure")) {
    if (p.path != PathKind::Triaxial) throw InputError("option --confining-pressure is only for --path triaxial");
    p.confining_pressure = toDouble("--confining-pressure", o.at("--confining-pressure"));
    if (!(p.confining_pressure >= 0)) throw InputError("option --confining-pressure must be >= 0");
  }
  if (o.count("--steps")) p.steps = toInt("--steps", o.at("--steps"));
  if (o.count("--max-strain")) p.max_strain = toDouble("--max-strain", o.at("--max-strain"));
  if (p.path == PathKind::Table) {
    const std::string file = required(o, "--table", "a CSV file with dim^2 entries of F per row");
    std::ifstream in(file);
    if (!in) throw InputError("option --table: cannot open '" + file + "'");
    p.table = readDeformationTable(in, p.dim, file);
  } else if (o.count("--table")) {
    throw InputError("option --table is only for --path table");
  }
  const std::vector<PathRecord> records = runPath(p);
  const std::string output = o.count("--output") ? o.at("--output") : "-";
  if (output == "-") {
    writePathCsv(records, p.dim, std::cout);
  } else {
    // Atomically: <output>.tmp, renamed over <output> once complete; a failed write (disk full,
    // ulimit -f) removes the .tmp and leaves any earlier <output> as it was (exit 1).
    const std::string tmp = output + ".tmp";
    std::ofstream out(tmp);
    if (!out) throw InputError("option --output: cannot create '" + tmp + "': " + std::strerror(errno));
    writePathCsv(records, p.dim, out);
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error("option --output: writing '" + tmp + "' failed (disk full or file size limit?)");
    }
    if (std::rename(tmp.c_str(), output.c_str()) != 0) {
      const int err = errno;
      std::remove(tmp.c_str());
      throw std::runtime_error("option --output: cannot rename '" + tmp + "' to '" + output + "': " + std::strerror(err));
    }
  }
  return kExitOk;
}

// Random trial states through the return mapping: calls per second for every model and dimension,
// for projectPrincipal (the principal-space kernel), projectDeformation (SVD + kernel + rebuild)
// and whole batch lines (JSON in and out).
// rate: μ(I) with glass beads (Jop et al. 2006) at dt = 1e-5 s instead of φ = 30°.
template <int D>
void benchmark(Model m, int n, bool rate) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const Elasticity e{m, 1e5, 1e5};
  const double dt = rate ? 1e-5 : 0;
  const DruckerPrager dp = rate ? DruckerPrager::fromMuOfI(MuOfI{{0.382, 0.643, 0.279, 0.53e-3, 2450}}, D)
                                : DruckerPrager::fromFrictionAngle(30, FrictionMatch::Compression);
  std::vector<Vec<D>> h(n);
  std::vector<Mat<D>> F(n);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < D; ++i) h[k](i) = u(rng);
    F[k] = randomRotation<D>(rng) * h[k].array().exp().matrix().asDiagonal() * randomRotation<D>(rng);
  }
  // thread CPU time: meaningful on a shared machine
  const auto now = [] {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e9 + t.tv_nsec;
  };
  double sink = 0;
  long projected = 0, iterations = 0;
  const double t0 = now();
  for (int k = 0; k < n; ++k) {
    const Projection<D> pr = projectPrincipal<D>(e, dp, h[k], dt);
    sink += pr.h(0);
    if (pr.kind == ReturnCase::Projected) ++projected, iterations += pr.iterations;
  }
  const double t1 = now();
  for (int k = 0; k < n; ++k) sink += projectDeformation<D>(e, dp, F[k], dt).tau(0, 0);
  const double t2 = now();
  const int lines = rate ? 0 : std::min(n, 200000);  // batch lines: constant friction only
  char buf[256];
  for (int k = 0; k < lines; ++k) {
    int len = std::snprintf(buf, sizeof buf, "{\"model\": \"%s\", \"dim\": %d, \"mu\": 1e5, \"lambda\": 1e5, "
                            "\"friction_angle_deg\": 30, \"friction_match\": \"compression\", \"fhat\": [%.17g, %.17g%s",
                            modelName(m), D, std::exp(h[k](0)), std::exp(h[k](1)), D == 3 ? ", " : "]}");
    if (D == 3) std::snprintf(buf + len, sizeof buf - len, "%.17g]}", std::exp(h[k](D - 1)));
    sink += processBatchLine(buf, k + 1).json.size();
  }
  const double t3 = now();
  const auto ns = [](double a, double b) { return b - a; };
  std::printf("%-19s%s %d  %9.1f %9.3g  %9.1f %9.3g  %9.1f %9.3g  %5.1f%%  %5.2f\n", modelName(m),
              rate ? " mu(I)" : "      ", D,
              ns(t0, t1) / n, 1e9 * n / ns(t0, t1), ns(t1, t2) / n, 1e9 * n / ns(t1, t2), lines ? ns(t2, t3) / lines : 0.0,
              lines ? 1e9 * lines / ns(t2, t3) : 0.0, 100.0 * projected / n, projected ? double(iterations) / projected : 0.0);
  if (sink == 12345.678) std::printf(" ");
}

int runBatchMode(int argc, char** argv) {
  const auto o = parseOptions(argc, argv, {"--benchmark"});
  if (o.count("--benchmark")) {
    const int n = toInt("--benchmark", o.at("--benchmark"));
    std::printf("# %d random trial states per row (h uniform in [-0.3, 0.3], phi = 30 deg compression match, or mu(I)\n"
                "# of glass beads at dt = 1e-5 s; mu = lambda = 1e5)\n", n);
    std::printf("# model              D  principal ns  calls/s  deformation ns calls/s  batch-line ns calls/s  projected  mean-its\n");
    for (Model m : {Model::StvkHencky, Model::Quartic, Model::UnilateralQuartic})
      for (bool rate : {false, true}) {
        benchmark<2>(m, n, rate);
        benchmark<3>(m, n, rate);
      }
    return kExitOk;
  }
  std::ios::sync_with_stdio(false);
  return runBatch(std::cin, std::cout);
}

}  // namespace

int main(int argc, char** argv) {
  // Past the file-size limit (ulimit -f) a write fails with EFBIG and is reported, instead of
  // SIGXFSZ killing the program with the .tmp left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "path") return runPathMode(argc, argv);
    if (mode == "batch") return runBatchMode(argc, argv);
    if (mode == "-h" || mode == "--help") {
      std::fputs(usage().c_str(), stdout);
      return kExitOk;
    }
    if (mode == "--version") {
      std::printf("%s\n", versionText());
      return kExitOk;
    }
    throw InputError(mode.empty() ? "missing mode (allowed: path, batch)"
                                  : "unknown mode '" + mode + "' (allowed: path, batch)");
  } catch (const InputError& err) {
    std::fprintf(stderr, "caldera-point: %s\n%s", err.what(), usage().c_str());
    return kExitBadInput;
  } catch (const NumericalError& err) {
    std::fprintf(stderr, "caldera-point: numerical failure: %s\n", err.what());
    return kExitNumerical;
  } catch (const std::exception& err) {
    std::fprintf(stderr, "caldera-point: %s\n", err.what());
    return kExitFailure;
  }
}
