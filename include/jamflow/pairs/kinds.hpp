#pragma once
// The registry of pair-interaction kinds (docs/interactions.md, "Adding an interaction").
//
// A rate-independent pair force (contact springs, repulsion, attraction, and whatever comes
// next) is a `ForceKind`: it declares, in one class, its name in outputs, whether the scene
// has it, its range, its activation test for a pair, its kernel and its stresslet. The
// InteractionModel holds the list (`InteractionModel::forces`, a value passed down, not a
// global); one generic pair loop (`visit_pair_forces`) evaluates them for the force
// right-hand sides, the r x F stress split and the snapshot records, and everything
// downstream (stress breakdown, rheology.csv columns eta_<name>, summary.json
// eta_contributions, snapshot /pairs/kind) is keyed by the kind's index and name.
//
// The two resistance kinds (lubrication and the contact dashpot) are not in that list: they
// are blocks of the resistance matrix, chosen per pair by evaluate_pairs (h <= 0: dashpot;
// 0 < h < cut-off: lubrication) and read by the hydro assembly from PairState. Their place in
// the stress breakdown is declared by the `ResistanceKind` constants below.
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "jamflow/pairs/pair_state.hpp"

namespace jamflow::pairs {

/// One scene parameter of a force kind, in the kind's section [<name>] of the scene
/// (docs/interactions.md, "Scene parameters"): what the parser checks and docs/scene-keys.md
/// shows. simulation::scene_schema hands these to config; pairs does not see the scene.
///
/// Every value is held as a double (InteractionModel::parameters, config's Scene::declared):
/// a boolean as 0 or 1, an integer exactly (its range lies within +-2^53), a choice as the
/// index of the chosen name in `choices` (0, 1, ...). One representation keeps the scene's
/// values and the model's parameters one plain map; the names stay with the declaration.
struct KindParameter {
  enum class Type { real, boolean, integer, choice };
  std::string key;
  Type type = Type::real;
  double default_value = 0.0;  ///< a boolean as 0 or 1; a choice as its index in `choices`
  /// Range of a real or an integer: "[a, b]", "(a, b]", "> a", ... (docs/scene-keys.md,
  /// "Rules"); unused for a boolean or a choice.
  std::string allowed;
  std::string doc;                     ///< one line: what it is
  std::string unit;                    ///< "a", "F0", "units of abar"; empty for a pure number, a boolean or a choice
  std::vector<std::string> choices{};  ///< the names a choice allows, in index order
  /// The docs/scene-keys.md "meaning (with unit)" text: "<doc>, in <unit>".
  std::string meaning() const { return unit.empty() ? doc : doc + ", in " + unit; }
};

/// A rate-independent pair force. Implementations are immutable (the registry shares them
/// between copies of an InteractionModel); parameters come from the model or are members.
class ForceKind {
 public:
  virtual ~ForceKind() = default;
  /// Name in outputs: the stress breakdown and its columns eta_<name> (rheology.csv),
  /// summary.json eta_contributions.<name>, snapshot kind names. Kinds that share a name add
  /// into one contribution.
  virtual std::string name() const = 0;
  /// Whether the run has this force at all; an absent kind is skipped by every loop (its
  /// contribution is then zero, and its output columns stay).
  virtual bool present(const InteractionModel&) const { return true; }
  /// Centre distance below which the force can act (the pair list covers the largest range).
  virtual double range(const InteractionModel& m, double ai, double aj) const = 0;
  /// Whether the force acts on pair p (radii ai, aj). The one activation test of the kind:
  /// forces, stress and snapshots all use it.
  virtual bool acts(const PairState& p, double ai, double aj, const InteractionModel& m) const = 0;
  /// Force and torque on i and on j (called only where acts()).
  virtual interactions::PairForceTorque force(const PairState& p, const ParticleStore& store,
                                              const ContactBook& contacts, const InteractionModel& m) const = 0;
  /// Stresslet of the pair, in F0 a (docs/method.md section 8.2): r x F_i by default.
  virtual SymTensor stresslet(const PairState& p, const interactions::PairForceTorque& f) const {
    return interactions::pair_force_stress(p.r, f.fi);
  }
  /// The snapshot's /pairs/normal_force of the record: |F_i| by default.
  virtual double normal_force(const PairState& p, const interactions::PairForceTorque& f) const;
  /// The kind's scene parameters, section [name()] (none by default). Their values reach the
  /// model as InteractionModel::parameters["<name>.<key>"] before configure() is called.
  virtual std::vector<KindParameter> parameters() const { return {}; }
  /// Reads the kind's values from m.parameters into the model fields it uses (a kind that reads
  /// m.parameters itself needs none).
  virtual void configure(InteractionModel&) const {}
};

/// How a resistance kind's stress is attributed in the breakdown (docs/method.md section 8):
/// its stress under velocities driven by some forces goes to `contribution`, or, with
/// `stress_to_driver`, to the contribution of those forces (the flow's to `contribution`).
struct ResistanceKind {
  std::string_view name;
  std::string_view contribution;
  bool stress_to_driver;
};
/// Lubrication (G:U, H:Omega, M:E stresslets, docs/method.md sections 2, 8.1) and the solvent.
inline constexpr ResistanceKind kLubrication{"lubrication", "hydrodynamic", true};
/// The contact dashpot (r x F of the full relative motion, docs/method.md section 3.3).
inline constexpr ResistanceKind kDashpot{"dashpot", "contact", false};

/// Names of the stress contributions, in output order: the resistance kinds' contributions,
/// then each force kind's name, each name once ("hydrodynamic", "contact", "repulsion",
/// "attraction" for the standard kinds). Index 0 is the hydrodynamic one.
std::vector<std::string> contribution_names(const InteractionModel& m);
/// The contribution index (into contribution_names) of each force kind.
std::vector<std::size_t> contribution_of_kinds(const InteractionModel& m);
/// Index of `name` in `names`; throws std::logic_error if absent.
std::size_t index_of(const std::vector<std::string>& names, std::string_view name);

/// The generic pair loop: calls visit(kind index, pair, force) for every present force kind
/// that acts on every pair, pair by pair in list order, kinds in registry order.
void visit_pair_forces(
    const ParticleStore& store, const std::vector<PairState>& pairs, const ContactBook& contacts,
    const InteractionModel& m,
    const std::function<void(std::size_t, const PairState&, const interactions::PairForceTorque&)>& visit);

}  // namespace jamflow::pairs
