#pragma once
// Bulk stress as the Batchelor average of the particle stresslets (docs/method.md section 8):
//   sigma = 2 eta0 E_inf + (1/V) sum_i S_i,
// with S_i from lubrication (G:U, H:Omega and M:E terms), the contact dashpots (r x F) and
// the force kinds of pairs/kinds.hpp (their stresslets, summed by the pair loop).
// Every function here returns this rank's partial sum over its OWNED particles in
// F0 a (not divided by V, not reduced); `finish` reduces and converts to sigma0 units.
#include <mpi.h>

#include <string>
#include <string_view>
#include <vector>

#include "jamflow/pairs/pair_state.hpp"

namespace jamflow::stress {

/// Stress of one velocity field (non-affine u, w, owned + ghosts): the lubrication
/// "G:U + H:Omega" stresslets and the dashpot r x F. `affine_rate` is the shear rate of
/// the affine motion that comes with this field (1 for the rate-proportional part, 0 for
/// the rate-independent ones); only the dashpot resists it (it acts on full velocities).
struct VelocityStress {
  SymTensor lubrication;
  SymTensor dashpot;
};
VelocityStress velocity_stress(const ParticleStore& store, const std::vector<pairs::PairState>& pairs,
                               const std::vector<Vec3>& u, const std::vector<Vec3>& w, double affine_rate,
                               const pairs::InteractionModel& model);

/// Lubrication "M:E" stresslets at unit rate.
SymTensor strain_stress(const ParticleStore& store, const std::vector<pairs::PairState>& pairs,
                        const pairs::InteractionModel& model);
// The r x F stresslets of the rate-independent force kinds (springs, repulsion, attraction, ...)
// are summed by the generic pair loop with their forces: pairs::ForceTerms::stress.
/// Solvent 2 eta0 E_inf at unit rate, times the volume (so that it adds to the sums above
/// on ONE rank before `finish`): 2 E / (6 pi) * V in internal units. Rank 0 adds it.
SymTensor solvent_stress_times_volume(double volume);

/// Collective: sum over ranks, divide by V and convert F0/a^2 -> sigma0 (x 6 pi).
SymTensor finish(MPI_Comm comm, const SymTensor& local_sum, double volume);
/// Several tensors in one reduction.
std::vector<SymTensor> finish(MPI_Comm comm, const std::vector<SymTensor>& local_sums, double volume);

/// Stress in sigma0 units, split by what produces it (the paper's Fig. 3 decomposition), one
/// part per contribution name (pairs::contribution_names: "hydrodynamic", "contact",
/// "repulsion", "attraction" and any further force kind). hydrodynamic = solvent + M:E + G:U
/// of the flow-driven velocities; a force kind's part = its stresslets + G:U of the
/// velocities its forces drive; the dashpots' r x F (of every part's velocities) goes to
/// "contact" (pairs::kDashpot).
struct StressBreakdown {
  std::vector<std::string> names;
  std::vector<SymTensor> parts;
  SymTensor total() const;
  /// The part called `name`; throws std::out_of_range if there is none.
  const SymTensor& at(std::string_view name) const;
};

}  // namespace jamflow::stress
