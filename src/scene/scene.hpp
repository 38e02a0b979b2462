// The resolved scene: what a YAML scene file says, validated, with every default filled in.
// Dimension-free (vectors have `dimension` entries) so that one parser serves 2D and 3D.
#pragma once
#include <array>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace caldera {

using Vector = std::vector<double>;  // `dimension` entries

// Effects a scene can call for. Only listed effects run, allocate fields or create solver objects.
enum class Effect {
  Mechanics,         // P2G/G2P of momentum, grid velocity update, advection, elastic stress
  Gravity,           // body force on the grid
  Plasticity,        // Drucker-Prager return mapping for sand materials
  Heat,              // implicit heat conduction
  PhaseChange,       // melting/freezing with latent heat
  ThermalExpansion,  // F = F_E F_theta
  PlasticHeating,    // dissipated elastic energy becomes heat
};
const char* effectName(Effect e);
const std::vector<std::string>& effectNames();  // allowed values, in the order above

enum class KernelOrder { Linear = 1, Quadratic = 2, Cubic = 3 };
constexpr int kernelSupport(KernelOrder k) { return static_cast<int>(k) + 1; }  // nodes per axis

// The other choices a scene makes. Each enum has one table of the names scenes use, in enum order;
// the schema's allowed values, describe() and the messages all read it.
// Elastic models: the three Hencky ones are the sand models (spec §2.1).
enum class Model { FixedCorotated, NeoHookean, StvkHencky, Quartic, UnilateralQuartic };
const std::vector<std::string>& modelNames();
const char* modelName(Model m);
inline bool isHencky(Model m) {
  return m == Model::StvkHencky || m == Model::Quartic || m == Model::UnilateralQuartic;
}
// A Hencky model (the ones with a return mapping) by its name in modelNames() (command line, batch
// input); throws InputError naming the allowed values.
Model parseHenckyModel(const std::string& name);
// Their names from modelNames(), joined by `separator` (usage, messages).
std::string henckyModelNames(const std::string& separator);
// How a friction angle φ becomes the Drucker–Prager α (docs/sand.md, "friction match"):
// plane_strain and compression in 2D, compression, extension and inscribed in 3D.
enum class FrictionMatch { PlaneStrain, Compression, Extension, Inscribed };
const std::vector<std::string>& frictionMatchNames();
const char* frictionMatchName(FrictionMatch m);
std::vector<std::string> frictionMatchNames(int dimension);  // the ones that make sense there
FrictionMatch defaultFrictionMatch(int dimension);           // plane_strain (2D), compression (3D)
// The friction coefficient of a sand material: constant (a friction angle or α), or μ(I).
enum class FrictionLaw { Constant, MuOfI };
const std::vector<std::string>& frictionLawNames();
struct MuOfIParameters {  // μ(I) = μ_s + (μ_2 − μ_s)/(1 + I_0/I), I = γ̇_p d √(ρ_s/p) (docs/sand.md)
  double mu_s = 0, mu_2 = 0, I_0 = 0;
  double grain_diameter = 0, grain_density = 0;  // d [m], ρ_s [kg/m^3]
};
enum class Shape { Box, Sphere, File };
const std::vector<std::string>& shapeNames();
const char* shapeName(Shape s);
enum class HeatIntegrator { BackwardEuler, BDF2, CrankNicolson };
const std::vector<std::string>& heatIntegratorNames();
const char* heatIntegratorName(HeatIntegrator i);
enum class HeatTransfer { Pic, Flip, Blend, Affine };
const std::vector<std::string>& heatTransferNames();
const char* heatTransferName(HeatTransfer t);
enum class HeatOperator { Auto, Assembled, MatrixFree };
const std::vector<std::string>& heatOperatorNames();
const char* heatOperatorName(HeatOperator o);
enum class MomentumIntegration { Explicit, Implicit };  // time.integrator
const std::vector<std::string>& momentumIntegrationNames();
const char* momentumIntegrationName(MomentumIntegration i);
enum class HessianForm { MatrixFree, Assembled };  // time.hessian: how the implicit solve applies it
const std::vector<std::string>& hessianFormNames();
const char* hessianFormName(HessianForm h);
enum class Partitioner { Sfc, Metis };
const std::vector<std::string>& partitionerNames();
const char* partitionerName(Partitioner p);

struct Table {  // piecewise-linear function of temperature, clamped outside the range
  std::vector<double> temperature, value;
};

struct MaterialSpec {
  std::string name;
  std::optional<Model> model;  // none without mechanics
  double density = 0;  // kg/m^3
  double mu = 0, lambda = 0;  // Lame parameters (or from youngs_modulus/poisson_ratio)
  // Drucker-Prager (sand models): friction angle in degrees and how it is matched, or alpha given
  // directly. friction_match is set (given or the dimension's default) whenever the angle is.
  std::optional<double> friction_angle_deg, alpha;
  std::optional<FrictionMatch> friction_match;
  std::optional<MuOfIParameters> mu_of_I;  // friction_law: mu_of_I (instead of the angle or alpha)
  bool volume_correction = false;  // separated sand re-packs without stress (docs/sand.md)
  // Heat
  double specific_heat = 0;  // J/(kg K)
  double conductivity = 0;   // W/(m K)
  // Couplings (section 3 of the spec); present only when the scene gives them.
  std::optional<double> expansion_coefficient;  // beta, 1/K
  std::optional<double> reference_temperature;  // theta_ref, K
  std::optional<double> taylor_quinney;         // chi
  std::optional<double> melting_temperature, latent_heat;  // K, J/kg
  double melted_mu_factor = 1e-3;  // how much softer the melted phase is
  std::map<std::string, Table> tables;  // "mu", "lambda", "friction_angle_deg", "conductivity", "specific_heat"
  int line = 0;  // where it was defined, for later error messages
};

struct BodySpec {
  Shape shape = Shape::Box;
  Vector lower, upper;     // box
  Vector center;           // sphere
  double radius = 0;       // sphere
  std::string path;        // file: CSV with header, columns x,y[,z][,vx,vy[,vz]][,temperature][,mass,volume]
  std::string material;    // name of a MaterialSpec
  int material_index = 0;  // resolved index into Scene::materials
  int particles_per_cell = 0;  // per cell (a power of the dimension is placed on a lattice), default 2^D
  bool jitter = false;         // random offsets inside the lattice cell (seeded, reproducible)
  Vector velocity;             // initial, default zero
  double temperature = 0;      // initial, K (heat)
  int line = 0;
};

enum class WallType { Sticky, Slip, Separating };

struct WallSpec {
  WallType type = WallType::Separating;
  double friction = 0;        // Coulomb coefficient for slip/separating
  // Heat boundary condition on this wall: insulated (default), prescribed temperature or flux.
  std::optional<double> temperature;  // K
  std::optional<double> heat_flux;    // W/m^2 into the body
};

struct HeatSourceSpec {  // volumetric source on particles inside a box
  Vector lower, upper;
  double power_density = 0;  // W/m^3
};

struct FixedTemperatureRegion {  // particles inside the box are held at a temperature
  Vector lower, upper;
  double temperature = 0;
};

struct HeatSpec {
  HeatIntegrator integrator = HeatIntegrator::BackwardEuler;
  KernelOrder kernel = KernelOrder::Linear;    // B-spline of the heat operator and transfers (<= kernel)
  HeatTransfer transfer = HeatTransfer::Affine;
  double flip_blend = 1.0;                    // 1 = pure FLIP, 0 = pure PIC (for "blend")
  HeatOperator operator_type = HeatOperator::Assembled;
  double dt = 0;  // heat-only scenes: fixed time step (0 = from time.dt_max); with mechanics: heat's own step
  int every = 0;  // with mechanics: one heat solve every `every` mechanics steps (0 = not given)
  std::vector<HeatSourceSpec> sources;
  std::vector<FixedTemperatureRegion> fixed;
};

struct Scene {
  std::string file;  // path it came from
  std::string text;  // the YAML it was read from (its hash ties checkpoints to the scene)
  int dimension = 2;
  Vector lower, upper;
  double dx = 0;
  int block_size = 4;  // grid nodes per block edge
  KernelOrder kernel = KernelOrder::Quadratic;
  double flip_blend = 0;  // mechanics G2P: 0 = APIC, beta > 0 adds beta (v_p - sum N_i v_i^n) (FLIP part)
  // time
  double end_time = 0;
  int frames = 1;
  double cfl = 0.4;
  double dt_max = 1e-3;
  double dt_min = 1e-12;  // below this the run stops (numerical trouble)
  MomentumIntegration momentum_integrator = MomentumIntegration::Explicit;
  HessianForm hessian = HessianForm::MatrixFree;
  Vector gravity;         // default (0, -9.81[, 0])
  std::set<Effect> effects;
  std::vector<MaterialSpec> materials;
  std::vector<BodySpec> bodies;
  std::array<WallSpec, 6> walls;  // x_lower, x_upper, y_lower, y_upper, z_lower, z_upper
  // The wall layer: node rows at a face that get the wall condition; the wall plane runs through the
  // innermost. Default: the kernel's support (parsing sets it from the scene's kernel).
  int boundary_cells = kernelSupport(KernelOrder::Quadratic);
  HeatSpec heat;
  // output
  std::string output_directory = "output";
  bool write_output = true;
  int checkpoint_every_frames = 0;  // 0 = no periodic checkpoints
  // parallel
  Partitioner partitioner = Partitioner::Sfc;
  double rebalance_threshold = 1.10;  // max/mean step cost that triggers a repartition
  unsigned seed = 1;

  bool has(Effect e) const { return effects.count(e) > 0; }
};

// Reads and validates a scene. Throws InputError("file:line: key: what is wrong; allowed: ...").
Scene loadScene(const std::string& path);
// Same, from text (tests); `name` is used in messages.
Scene parseScene(const std::string& yaml, const std::string& name);
// A human-readable dump of the resolved scene (caldera check).
std::string describe(const Scene& scene);

}  // namespace caldera
