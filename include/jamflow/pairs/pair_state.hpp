#pragma once
// Per-pair state of one configuration: geometry through the sheared periodic images, which
// interactions are active, and their resistance blocks. Evaluated once per velocity
// evaluation and shared by the matrix assembly, the force right-hand sides and the stress.
#include <string>
#include <string_view>
#include <vector>

#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/neighbour/pair_list.hpp"
#include "jamflow/pairs/contact_book.hpp"
#include "jamflow/pairs/interaction_model.hpp"
#include "jamflow/particles/particle_store.hpp"

namespace jamflow::pairs {

struct PairState {
  std::uint32_t i = 0, j = 0;  ///< local indices, gid[i] < gid[j]
  Vec3 r, n;                   ///< r = x_j(image) - x_i, n = r/|r|
  double dist = 0.0;
  double h = 0.0;    ///< reduced gap 2r/(a_i+a_j) - 2
  double gap = 0.0;  ///< surface gap r - a_i - a_j
  int y_image = 0;
  bool lubricated = false;                    ///< 0 < h < lubrication cut-off
  bool contact = false;                       ///< h <= 0: spring + dashpot
  interactions::ResistanceCoefficients coef;  ///< scaled: lubrication or dashpot factors
  interactions::LubricationModel resistance_model = interactions::LubricationModel::none;

  /// The pair's 6x6 resistance blocks (valid if lubricated || contact). Computed on demand
  /// from coef and n: storing them would make every pair state ~1.5 kB and the pair pass
  /// memory-bound.
  interactions::PairBlocks blocks(interactions::BlockRows rows = interactions::BlockRows::both) const {
    return interactions::pair_resistance(coef, n, resistance_model, rows);
  }
  /// The block rows this rank needs: those of its owned particles (one for a pair cut by
  /// the decomposition, both otherwise).
  interactions::BlockRows owned_rows(std::size_t n_owned) const {
    if (i >= n_owned) return interactions::BlockRows::of_j;
    return j >= n_owned ? interactions::BlockRows::of_i : interactions::BlockRows::both;
  }
  /// Whether this rank accounts for the pair once for all ranks (its whole stresslet, its
  /// snapshot record): the rank that owns i, the lower gid. A pair cut by the decomposition
  /// is thus counted by one rank.
  bool counted_here(std::size_t n_owned) const { return i < n_owned; }
};

/// Geometry and activation of every listed pair. `in_matrix[k]` says whether pair k has a
/// block in the resistance matrix (set at list build); an active pair outside it is a bug
/// of the rebuild criterion and throws.
std::vector<PairState> evaluate_pairs(const LeesEdwards& le, const ParticleStore& store,
                                      const std::vector<neighbour::Pair>& list, const std::vector<char>& in_matrix,
                                      const InteractionModel& model);

/// Linearly implicit normal contact springs (docs/integrator.md, "Implicit contact springs"):
/// the normal dashpot of every contact gains the spring's stiffness times theta, so that a
/// stage's force balance holds F_spring + theta K U: X-type coefficients by 1 + 4 kn theta/c_n
/// (c_n of dashpot_factors). The tangential spring stays explicit (measured bias, same page).
void add_implicit_spring_share(std::vector<PairState>& pairs, const InteractionModel& model, double theta);

/// Pairs of the list that can become lubricated or touch before the next rebuild:
/// within the lubrication range plus the skin.
std::vector<char> matrix_pairs(const LeesEdwards& le, const ParticleStore& store,
                               const std::vector<neighbour::Pair>& list, const InteractionModel& model, double skin);

/// Non-hydrodynamic and flow-driven force/torque densities on the owned particles, each
/// 6 doubles (F, T) per owned particle. `flow` is per unit shear rate.
struct ForceTerms {
  std::vector<double> flow;  ///< R_FE:E (lubrication) and -R_dash U_inf (dashpots), rate 1
  /// Contribution names (contribution_names(model)); the vectors below are indexed alike.
  std::vector<std::string> names;
  /// Rate-independent force densities of the force kinds of each contribution (pairs/kinds.hpp);
  /// empty where no present kind has that name (always for the hydrodynamic one).
  std::vector<std::vector<double>> forces;
  /// This rank's sum of those kinds' stresslets over the pairs it counts (counted_here), F0 a.
  std::vector<SymTensor> stress;
  /// forces of contribution `name` (throws std::logic_error if there is none of that name).
  const std::vector<double>& of(std::string_view name) const;
};

/// Unit-rate rate-of-strain tensor E_inf and vorticity for our axes (docs/conventions.md).
SymTensor unit_strain_rate();

ForceTerms evaluate_forces(const ParticleStore& store, const std::vector<PairState>& pairs, const ContactBook& contacts,
                           const InteractionModel& model);

/// Unit-rate affine motion seen by a pair: (U_inf(x_j image) - U_inf(x_i), Omega_inf).
struct AffinePair {
  Vec3 du;     ///< relative affine velocity j - i, rate 1
  Vec3 omega;  ///< affine angular velocity, rate 1
};
AffinePair unit_affine(const PairState& p);

/// Relative tangential surface velocity of a contact for non-affine velocities u, w and
/// shear rate `rate` (total velocities are u + U_inf, w + Omega_inf).
Vec3 contact_surface_velocity(const PairState& p, const ParticleStore& store, const std::vector<Vec3>& u,
                              const std::vector<Vec3>& w, double rate);

/// Bring the contact book in line with the pair states after a move: start new contacts,
/// drop broken ones, and advance the stretch of persisting ones from `previous` with the
/// surface velocity `v_surface[k]` over dt (Heun: the average of predictor and corrector).
/// n_old[k] is the pair direction at the start of the step.
void update_contacts(const std::vector<PairState>& now, const ParticleStore& store, const std::vector<Vec3>& n_old,
                     const std::vector<Vec3>& v_surface, double dt, const ContactBook& previous, ContactBook& contacts,
                     const InteractionModel& model);

}  // namespace jamflow::pairs
