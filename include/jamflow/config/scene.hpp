#pragma once
// Typed scene configuration: a TOML scene file parsed once, at the edge, into plain structs.
// Every key has a type, a default and an allowed range; the full list (the specification)
// is docs/scene-keys.md, and a unit test keeps the parser and that table in agreement.
//
// Units (docs/conventions.md): lengths in a (small radius), forces in F0 (repulsion
// amplitude), stresses in sigma0 = F0/(6 pi a^2), times in 6 pi eta0 a^2/F0, strain
// dimensionless, spring constants in F0/a.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "jamflow/input_error.hpp"

namespace jamflow::config {

enum class LubricationModel { tangential, normal, none };
/// Which rotational stresslet resistance enters the stress (docs/method.md section 8.1).
enum class RotationalStresslet { jeffrey, lfdem };
enum class ShearControl { stress, rate };
enum class IntegratorMethod { heun, euler };
enum class Preconditioner { pbjacobi, icc };
/// What the rank partition balances: owned particles (deterministic) or measured speed.
enum class Balance { particles, time };

std::string to_string(LubricationModel v);
std::string to_string(RotationalStresslet v);
std::string to_string(ShearControl v);
std::string to_string(IntegratorMethod v);
std::string to_string(Preconditioner v);
std::string to_string(Balance v);

/// One key of a section declared outside config (docs/interactions.md, "Scene parameters"):
/// the force kinds' parameters, which simulation hands to the parser (config knows no kinds).
/// Scene::declared holds every value as a double: a boolean as 0 or 1, an integer exactly, a
/// choice as the index of its name in `choices`.
struct DeclaredKey {
  enum class Type { real, boolean, integer, choice };
  std::string key;
  Type type = Type::real;
  double default_value = 0.0;  ///< a boolean as 0 or 1; a choice as its index in `choices`
  /// A real's or an integer's range as detail::Range reads it ("(0, 1]"; an integer's bounds
  /// within +-2^53); unused for a boolean or a choice.
  std::string allowed;
  std::string meaning;                 ///< the docs/scene-keys.md "meaning (with unit)" text, one line
  std::vector<std::string> choices{};  ///< the names a choice allows, in index order
};
struct Scene;
struct DeclaredSection {
  std::string name;
  std::vector<DeclaredKey> keys;
  /// A check across sections (e.g. a value that needs another section's setting), run with
  /// config's own cross-key checks once every key is read; it throws SceneError. Optional.
  std::function<void(const Scene&)> check{};
};
/// The declared sections of a parse, placed after [particles] in their order (scene_keys(),
/// to_toml, error messages). Empty: the sections of config alone.
using SceneSchema = std::vector<DeclaredSection>;

/// The whole resolved scene. Defaults are the documented defaults; a default-constructed
/// Scene is NOT valid on its own (stress control needs shear.stress).
struct Scene {
  struct Particles {
    int count = 500;                  ///< N
    double volume_fraction = 0.56;    ///< phi
    double size_ratio = 1.4;          ///< large radius / small radius
    double small_volume_share = 0.5;  ///< phi_small / phi (0.5: equal volume fractions)
    std::uint64_t seed = 1;           ///< random seed for generated configurations
    std::string configuration;        ///< "" = generate; otherwise an absolute, normalised path
    auto tie() const { return std::tie(count, volume_fraction, size_ratio, small_volume_share, seed, configuration); }
  };
  struct Lubrication {
    LubricationModel model = LubricationModel::tangential;
    double regularisation = 1e-3;  ///< delta
    double max_gap = 0.5;          ///< reduced-gap cut-off
    double drag = 1.0;             ///< one-body Stokes drag coefficient
    RotationalStresslet rotational_stresslet = RotationalStresslet::jeffrey;
    auto tie() const { return std::tie(model, regularisation, max_gap, drag, rotational_stresslet); }
  };
  struct Shear {
    ShearControl control = ShearControl::stress;
    std::optional<double> stress;  ///< sigma / sigma0 (required for stress control)
    std::optional<double> rate;    ///< in F0/(6 pi eta0 a^2) (required for rate control)
    double strain = 1.0;           ///< total strain to run
    auto tie() const { return std::tie(control, stress, rate, strain); }
  };
  struct Integrator {
    IntegratorMethod method = IntegratorMethod::heun;
    double disp_max = 1e-3;   ///< a, largest displacement per step (adaptive dt)
    double error_tol = 1e-4;  ///< a, largest local-error estimate per Heun step; 0 = off (docs/integrator.md)
    double initial_dt = 1e-4;
    double max_dt = 1.0;
    bool implicit_contacts = false;  ///< linearly implicit normal springs (docs/integrator.md)
    auto tie() const { return std::tie(method, disp_max, error_tol, initial_dt, max_dt, implicit_contacts); }
  };
  struct Neighbour {
    double skin = 0.4;           ///< a
    double matrix_margin = 0.1;  ///< a; zero blocks kept beyond the lubrication range (<= skin)
    auto tie() const { return std::tie(skin, matrix_margin); }
  };
  struct Decomposition {
    double repartition_threshold = 1.2;    ///< max/mean load that triggers repartitioning
    Balance balance = Balance::particles;  ///< "time": shares by measured speed (not bitwise reproducible)
    int balance_interval = 200;            ///< steps between speed comparisons (balance = "time")
    double balance_threshold = 1.1;        ///< max/mean local-work time that triggers a repartition
    auto tie() const { return std::tie(repartition_threshold, balance, balance_interval, balance_threshold); }
  };
  struct Output {
    double data_interval = 0.01;             ///< strain between rheology rows
    double snapshot_interval = 0.5;          ///< strain; 0 = no snapshots
    double checkpoint_interval = 0.1;        ///< strain; 0 = none by strain
    double checkpoint_wall_seconds = 600.0;  ///< wall seconds; 0 = none by wall clock
    auto tie() const {
      return std::tie(data_interval, snapshot_interval, checkpoint_interval, checkpoint_wall_seconds);
    }
  };
  struct Statistics {
    double transient = 0.2;     ///< fraction of the strain discarded
    int blocks = 10;            ///< blocks for block averaging
    double target_error = 0.0;  ///< relative error of eta_r that ends a flowing run; 0 = off
    double min_strain = 1.0;    ///< strain before the target-error stop may end a run
    auto tie() const { return std::tie(transient, blocks, target_error, min_strain); }
  };
  struct State {
    double rest_rate_fraction = 0.01;
    double rest_strain = 0.01;
    double rest_time = 50.0;
    double jam_stress = 10.0;  ///< sigma0
    double max_time = 1e9;
    double saturation_ratio = 0.5;    ///< 0 disables the saturating-strain test
    double min_rest_time = 50.0;      ///< floor of the arrest window, 6 pi eta0 a^2/F0
    double creep_ratio = 0.5;         ///< largest gain ratio of a decaying creep; 0 disables that test
    int creep_intervals = 5;          ///< successive intervals of the creep test
    double creep_min_interval = 1.0;  ///< shortest interval of the creep test, 6 pi eta0 a^2/F0
    auto tie() const {
      return std::tie(rest_rate_fraction, rest_strain, rest_time, jam_stress, max_time, saturation_ratio, min_rest_time,
                      creep_ratio, creep_intervals, creep_min_interval);
    }
  };
  struct Run {
    double wall_limit = 0.0;  ///< seconds; 0 = none
    bool quiet = false;
    auto tie() const { return std::tie(wall_limit, quiet); }
  };
  /// Defaults: hydro::SolverOptions, the one set (docs/solver.md, "Defaults"); these equal it
  /// (tests/simulation/test_solver_fallback.cpp, SolverDefaults), since config may not use hydro.
  struct Solver {
    double ksp_rtol = 1e-4;  ///< docs/integrator.md, "Speed against error"
    int ksp_max_it = 10000;
    int guess_depth = 3;   ///< solutions per slot in the initial-guess projection (docs/solver.md)
    int pc_lag = 2;        ///< predictor assemblies per preconditioner factorisation (docs/solver.md)
    double overlap = 0.0;  ///< a; ghost layer in each rank's preconditioner block (docs/solver.md)
    Preconditioner preconditioner = Preconditioner::pbjacobi;  ///< docs/solver.md, "Default solver and why"
    std::string petsc_options;                                 ///< passed verbatim to PETSc (see petsc_options())
    auto tie() const {
      return std::tie(ksp_rtol, ksp_max_it, guess_depth, pc_lag, overlap, preconditioner, petsc_options);
    }
  };

  /// The values of the declared sections (SceneSchema), "section.key" -> value (a boolean as
  /// 0 or 1); a parse with a schema holds every declared key, defaults included.
  struct Declared {
    std::shared_ptr<const SceneSchema> schema;  ///< what the values were parsed against
    std::map<std::string, double> values;
    /// The value of "section.key"; throws std::out_of_range naming it when absent.
    double at(const std::string& name) const;
    auto tie() const { return std::tie(values); }
  };

  Particles particles;
  Declared declared;
  Lubrication lubrication;
  Shear shear;
  Integrator integrator;
  Neighbour neighbour;
  Decomposition decomposition;
  Output output;
  Statistics statistics;
  State state;
  Run run;
  Solver solver;

  auto tie() const {
    return std::tie(particles, declared, lubrication, shear, integrator, neighbour, decomposition, output, statistics,
                    state, run, solver);
  }
};

// Equality, field by field (used by the round-trip test and by restart checks).
#define JAMFLOW_CONFIG_EQ(T)                                                    \
  inline bool operator==(const T& a, const T& b) { return a.tie() == b.tie(); } \
  inline bool operator!=(const T& a, const T& b) { return !(a == b); }
JAMFLOW_CONFIG_EQ(Scene::Particles)
JAMFLOW_CONFIG_EQ(Scene::Declared)
JAMFLOW_CONFIG_EQ(Scene::Lubrication)
JAMFLOW_CONFIG_EQ(Scene::Shear)
JAMFLOW_CONFIG_EQ(Scene::Integrator)
JAMFLOW_CONFIG_EQ(Scene::Neighbour)
JAMFLOW_CONFIG_EQ(Scene::Decomposition)
JAMFLOW_CONFIG_EQ(Scene::Output)
JAMFLOW_CONFIG_EQ(Scene::Statistics)
JAMFLOW_CONFIG_EQ(Scene::State)
JAMFLOW_CONFIG_EQ(Scene::Run)
JAMFLOW_CONFIG_EQ(Scene::Solver)
JAMFLOW_CONFIG_EQ(Scene)
#undef JAMFLOW_CONFIG_EQ

/// A bad scene. what() is one line:
///   "scene: <key>: <problem>; allowed: <range or choices>"
///   "scene: cannot read '<path>': <reason>"
///   "scene: <path>:<line>:<col>: <toml message>"
/// A kind of InputError: the command line treats it as any other bad input (exit 2).
class SceneError : public InputError {
 public:
  using InputError::InputError;
};

/// Reads, overrides and validates a scene file. Each override is "section.key=value"; the
/// value is parsed as a TOML value, and a value that is not valid TOML is taken as a string
/// (so shear.control=rate works). Relative particles.configuration paths are resolved
/// against the directory of `path`. `schema`: the sections declared outside config (the
/// force kinds', simulation::scene_schema()), parsed and checked like config's own.
/// Throws SceneError (std::logic_error for a schema that clashes with config's sections or
/// whose default is out of its range).
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides, const SceneSchema& schema);

/// As load_scene, from TOML text; relative paths are resolved against base_dir.
Scene scene_from_string(const std::string& toml_text, const std::vector<std::string>& overrides,
                        const std::string& base_dir, const SceneSchema& schema);

/// The scene as TOML text, every key written; load_scene of it gives an equal Scene.
std::string to_toml(const Scene& scene);

/// The resolved scene as JSON, {"section": {"key": value}}; enums as strings, absent
/// optional values (shear.stress / shear.rate) as null.
nlohmann::json to_json(const Scene& scene);

/// solver.petsc_options split at whitespace (no quoting).
std::vector<std::string> petsc_options(const Scene& scene);

/// One documented key, as the parser knows it (type, default and allowed range as text;
/// docs/scene-keys.md holds the same four columns).
struct KeyDescription {
  std::string section;
  std::string key;
  std::string type;           ///< "integer", "float", "boolean" or "string"
  std::string default_value;  ///< as TOML text, or "none" for a key without default
  std::string allowed;        ///< the text used after "allowed:" in error messages
  std::string meaning;        ///< a declared key's "meaning (with unit)"; empty for config's own
};

/// Every key of every section (config's and the schema's), in the order of docs/scene-keys.md.
std::vector<KeyDescription> scene_keys(const SceneSchema& schema);

}  // namespace jamflow::config
