#pragma once
// Which pair interactions a scene has, with their parameters, in internal units
// (docs/conventions.md). Built once from the scene (simulation::model_from_scene); only the
// contact stiffness changes during a run (stiffness control). What a scene lacks is switched
// off here, and the pair loop skips it entirely (no attraction kernel at F_A = 0).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "jamflow/interactions/conservative.hpp"
#include "jamflow/interactions/contact.hpp"
#include "jamflow/interactions/lubrication.hpp"

namespace jamflow::pairs {

class ForceKind;  // pairs/kinds.hpp
/// The registry of rate-independent force kinds (pairs/kinds.hpp), in output order.
using ForceKinds = std::vector<std::shared_ptr<const ForceKind>>;
/// Contact springs, repulsion, attraction: snapshot kinds 0, 1, 2 (docs/output-formats.md).
ForceKinds standard_force_kinds();

struct InteractionModel {
  interactions::LubricationModel lubrication = interactions::LubricationModel::tangential;
  double regularisation = 1e-3;  ///< delta of 1/(h + delta)
  double max_gap = 0.5;          ///< reduced-gap cut-off of lubrication
  double drag = 1.0;             ///< one-body Stokes drag coefficient
  interactions::RotationalStresslet rotational = interactions::RotationalStresslet::jeffrey_yh;
  interactions::ContactParams contact{};
  double kt_ratio = 0.5;
  bool repulsion = true;
  double debye_length = 0.02;
  interactions::AttractionParams attraction{};
  /// The force kinds of the run (pairs/kinds.hpp); a test may append its own.
  ForceKinds forces = standard_force_kinds();
  /// The kinds' scene parameters, "<kind>.<key>" -> value (a boolean as 0 or 1), as
  /// simulation::model_from_scene sets them; ForceKind::configure reads its own from here.
  std::map<std::string, double> parameters;
  /// parameters.at(name); throws std::logic_error naming it when absent.
  double parameter(const std::string& name) const;

  bool has_attraction() const { return attraction.contact_force > 0.0; }
  /// Centre distance below which lubrication (and repulsion) act: reduced gap < cut-off.
  double lubrication_range(double ai, double aj) const;
  /// Centre distance below which attraction acts.
  double attraction_range(double ai, double aj) const;
  /// Interaction range of a pair: the largest range of the interactions present (lubrication
  /// and every present force kind).
  double pair_range(double ai, double aj) const;
  /// Set kn (and kt = kt_ratio kn).
  void set_normal_stiffness(double kn);
};

}  // namespace jamflow::pairs
