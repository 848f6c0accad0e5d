#include "jamflow/dynamics/velocity_solver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "jamflow/hydro/assembly.hpp"
#include "jamflow/pairs/kinds.hpp"

namespace jamflow::dynamics {

namespace {

/// The first owned particle whose force density (any term) is not finite, described; "" if
/// none. A local check, so that the stage agreement names the rank where a NaN appears
/// before the global solve spreads it to every rank (docs/architecture.md, "Failure protocol").
std::string non_finite_force(const ParticleStore& s, const pairs::ForceTerms& f) {
  auto first_bad = [&](const std::vector<double>& v, const std::string& name) -> std::string {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!std::isfinite(v[k]))
        return "the " + name + " force on particle " + std::to_string(s.gid[k / 6]) + " is not finite (" +
               std::to_string(v[k]) + ")";
    return {};
  };
  std::string why = first_bad(f.flow, "flow-driven");
  for (std::size_t t = 0; t < f.forces.size() && why.empty(); ++t) why = first_bad(f.forces[t], f.names[t]);
  return why;
}

/// Solution (6 per owned particle) -> Vec3 arrays over owned + ghost particles.
struct Field {
  std::vector<Vec3> u, w;
};

Field to_field(const Domain& d, const ParticleStore& s, const std::vector<double>& x) {
  // One halo exchange of the 6 components (not one for u and one for w): every exchange
  // is a synchronisation of the neighbouring ranks.
  std::vector<std::array<double, 6>> uw(s.size());
  for (std::size_t i = 0; i < s.n_owned; ++i) std::copy_n(x.data() + 6 * i, 6, uw[i].begin());
  d.forward(uw);
  Field f;
  f.u.resize(s.size());
  f.w.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    f.u[i] = {uw[i][0], uw[i][1], uw[i][2]};
    f.w[i] = {uw[i][3], uw[i][4], uw[i][5]};
  }
  return f;
}

std::vector<double> sum_terms(const std::vector<const std::vector<double>*>& terms, std::size_t n) {
  std::vector<double> out(n, 0.0);
  for (const auto* t : terms)
    if (t && !t->empty())
      for (std::size_t k = 0; k < n; ++k) out[k] += (*t)[k];
  return out;
}

bool all_zero(MPI_Comm comm, const std::vector<double>& v) {
  int local = 1, global = 1;
  for (double x : v)
    if (x != 0.0) {
      local = 0;
      break;
    }
  MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_LAND, comm);
  return global != 0;
}

// The ghosts within `width` (Chebyshev distance in the y-z plane) of a column this rank owns:
// the overlap of this rank's preconditioner block. Pairs cut by the decomposition that are
// close to contact have both particles near the boundary, so a thin layer holds most of the
// strong couplings that block Jacobi would drop (bench/results/partition_study/).
std::vector<PetscInt> overlap_blocks(const Domain& d, const ParticleStore& s, double width) {
  std::vector<PetscInt> out;
  if (width <= 0.0) return out;
  const int rank = d.decomposition().rank();
  const std::int64_t first = d.first_block(), last = first + static_cast<std::int64_t>(s.n_owned);
  std::vector<int> near;
  for (std::size_t i = s.n_owned; i < s.size(); ++i) {
    const std::int64_t block = d.block_index()[i];
    if (block >= first && block < last) continue;  // a periodic image of an own particle
    d.decomposition().ranks_near(s.position[i], width, near);
    if (std::binary_search(near.begin(), near.end(), rank)) out.push_back(static_cast<PetscInt>(block));
  }
  return out;  // MobilitySolver sorts and removes the images of one particle
}

constexpr std::size_t kHydro = 0;  // contribution_names puts the hydrodynamic one first

/// This rank's stress sums of each contribution (docs/method.md section 8), split into the
/// part proportional to the rate (at unit rate) and the rate-independent part.
struct BreakdownParts {
  std::vector<SymTensor> proportional, independent;
  std::vector<bool> has_proportional, has_independent;
};

BreakdownParts breakdown_parts(const ParticleStore& s, const std::vector<pairs::PairState>& ps,
                               const pairs::InteractionModel& m, const pairs::ForceTerms& f,
                               const std::vector<Field>& driven, const SymTensor& me,
                               const stress::VelocityStress& vs_flow, bool root, double volume) {
  const std::size_t n = f.names.size();
  const std::size_t lubrication = pairs::index_of(f.names, pairs::kLubrication.contribution);
  const std::size_t dashpot = pairs::index_of(f.names, pairs::kDashpot.contribution);
  BreakdownParts b{std::vector<SymTensor>(n), std::vector<SymTensor>(n), std::vector<bool>(n, false),
                   std::vector<bool>(n, false)};
  // Rate-proportional: the solvent, M:E and the lubrication G:U of the flow to lubrication's
  // contribution; the dashpot of the flow (with its affine part) to the dashpot's.
  b.proportional[lubrication] += me;
  b.proportional[lubrication] += vs_flow.lubrication;
  if (root) b.proportional[lubrication] += stress::solvent_stress_times_volume(volume);
  b.proportional[dashpot] += vs_flow.dashpot;
  b.has_proportional[lubrication] = b.has_proportional[dashpot] = true;
  // Rate-independent: each contribution's stresslets and the lubrication G:U of the
  // velocities its forces drive (lubrication follows its driver); the dashpot of every
  // driven field goes to the dashpot's contribution.
  std::vector<stress::VelocityStress> vs(n);
  for (std::size_t c = 0; c < n; ++c) {
    if (c == kHydro) continue;
    vs[c] = stress::velocity_stress(s, ps, driven[c].u, driven[c].w, 0.0, m);
    b.independent[c] += f.stress[c];
    b.independent[c] += vs[c].lubrication;
    b.has_independent[c] = true;
  }
  for (std::size_t c = 0; c < n; ++c)
    if (c != kHydro) b.independent[dashpot] += vs[c].dashpot;
  return b;
}

/// With a breakdown: the velocities driven by each contribution's forces, one solve per
/// contribution after the hydrodynamic one (slots 1, 2, ... in contribution order; a
/// contribution without forces gets zero velocities and keeps its slot number).
template <class Solve>
std::vector<Field> solve_by_contribution(MPI_Comm comm, const Domain& d, const ParticleStore& s,
                                         const pairs::ForceTerms& f, Solve& solve_slot) {
  std::vector<Field> driven(f.names.size());
  int slot = 1;
  for (std::size_t c = 0; c < f.names.size(); ++c) {
    if (c == kHydro) continue;
    const std::vector<double>& term = f.forces[c];
    driven[c] = term.empty() || all_zero(comm, term) ? Field{std::vector<Vec3>(s.size()), std::vector<Vec3>(s.size())}
                                                     : to_field(d, s, solve_slot(term, slot));
    ++slot;
  }
  return driven;
}

/// The sum of the driven fields (the hydrodynamic entry is empty and skipped).
Field sum_fields(const std::vector<Field>& driven, std::size_t n) {
  Field sum{std::vector<Vec3>(n), std::vector<Vec3>(n)};
  for (std::size_t c = 0; c < driven.size(); ++c) {
    if (c == kHydro) continue;
    for (std::size_t i = 0; i < n; ++i) {
      sum.u[i] += driven[c].u[i];
      sum.w[i] += driven[c].w[i];
    }
  }
  return sum;
}

/// The breakdown at shear rate `rate` from the reduced sums g (g[2 + c]: proportional part of
/// contribution c, g[2 + n + c]: its independent part).
stress::StressBreakdown combine(const BreakdownParts& parts, const std::vector<std::string>& names,
                                const std::vector<SymTensor>& g, double rate) {
  const std::size_t n = names.size();
  stress::StressBreakdown b{names, std::vector<SymTensor>(n)};
  for (std::size_t c = 0; c < n; ++c) {
    const SymTensor& p = g[2 + c];
    const SymTensor& q = g[2 + n + c];
    // Only the parts a contribution has are combined (no "+ 0" on a part it lacks).
    if (parts.has_proportional[c] && parts.has_independent[c])
      b.parts[c] = rate * p + q;
    else if (parts.has_proportional[c])
      b.parts[c] = rate * p;
    else
      b.parts[c] = q;
  }
  return b;
}

}  // namespace

VelocitySolver::VelocitySolver(MPI_Comm comm, const std::string& prefix, const hydro::SolverOptions& options)
    : comm_(comm), matrix_(comm, prefix), mobility_(matrix_, options) {}

void VelocitySolver::set_structure(const Domain& d, const ParticleStore& s, const std::vector<char>& in_matrix,
                                   bool renumbered) {
  const auto cols = hydro::block_structure(s, d.pairs(), in_matrix, d.block_index());
  const hydro::StructureChange change = matrix_.set_structure(static_cast<PetscInt>(s.n_owned),
                                                              static_cast<PetscInt>(d.first_block()), cols);
  mobility_.set_structure(change, overlap_blocks(d, s, mobility_.options().overlap_width));
  assembler_.prepare(matrix_, s, d.pairs(), in_matrix, d.block_index());
  // A rebuild may renumber the particles: old solutions are then no guesses.
  if (renumbered) mobility_.clear_warm_starts();
}

Motion VelocitySolver::solve(const Domain& d, const ParticleStore& s, const std::vector<pairs::PairState>& ps,
                             const pairs::ContactBook& contacts, const pairs::InteractionModel& m,
                             const ShearDrive& drive, double volume, stress::StressBreakdown* breakdown) {
  Motion mo;
  double t0 = MPI_Wtime();
  // Local work only: a failure here is agreed on before the collective assembly.
  const pairs::ForceTerms f = parallel::guarded(agreement_, parallel::Stage::assembly, [&] {
    assembler_.fill(s, ps, m.drag);
    pairs::ForceTerms terms = pairs::evaluate_forces(s, ps, contacts, m);
    if (agreement_ != nullptr && agreement_->inject_nan(parallel::Stage::assembly) && !terms.flow.empty())
      terms.flow[0] = std::numeric_limits<double>::quiet_NaN();  // test-only (fault_injection.hpp)
    if (const std::string why = non_finite_force(s, terms); !why.empty()) throw RunFailure(why);
    return terms;
  });
  mo.seconds_local = MPI_Wtime() - t0;
  assembler_.submit(matrix_);
  mobility_.matrix_assembled();
  const std::size_t n6 = 6 * s.n_owned;
  double t1 = MPI_Wtime();
  mo.seconds_assembly = t1 - t0;

  auto solve_slot = [&](const std::vector<double>& rhs, int slot) {
    std::vector<double> x(n6, 0.0);
    const auto st = mobility_.solve(rhs.data(), x.data(), slot);
    mo.cg_iterations += static_cast<int>(st.iterations);
    return x;
  };

  const bool need_split = drive.control == Control::stress || breakdown != nullptr;
  std::vector<const std::vector<double>*> rate_independent;  // the force terms of every contribution
  for (const auto& term : f.forces) rate_independent.push_back(&term);
  if (!need_split) {
    // Rate control, no stress needed: one solve of rate * flow + forces.
    std::vector<double> rhs = sum_terms(rate_independent, n6);
    for (std::size_t k = 0; k < n6; ++k) rhs[k] += drive.target * f.flow[k];
    Field v = to_field(d, s, solve_slot(rhs, 0));
    mo.seconds_solve = MPI_Wtime() - t1;
    mo.rate = drive.target;
    mo.u = std::move(v.u);
    mo.w = std::move(v.w);
    mo.shear_stress = std::numeric_limits<double>::quiet_NaN();
    return mo;
  }

  // Rate-proportional part (slot 0) and rate-independent part(s): with a breakdown, one
  // solve per contribution that has forces (slots 1, 2, ... in contribution order).
  Field flow = to_field(d, s, solve_slot(f.flow, 0));
  std::vector<Field> driven(f.names.size());  // velocities driven by each contribution's forces
  Field indep;
  if (breakdown) {
    driven = solve_by_contribution(comm_, d, s, f, solve_slot);
    indep = sum_fields(driven, s.size());
  } else {
    indep = to_field(d, s, solve_slot(sum_terms(rate_independent, n6), 1));
  }
  double t2 = MPI_Wtime();
  mo.seconds_solve = t2 - t1;

  // Stress of each part (docs/method.md sections 6, 8): sigma_xy = rate * S_prop + S_indep.
  const bool root = d.decomposition().rank() == 0;
  const auto vs_flow = stress::velocity_stress(s, ps, flow.u, flow.w, 1.0, m);
  const auto vs_indep = stress::velocity_stress(s, ps, indep.u, indep.w, 0.0, m);
  const SymTensor me = stress::strain_stress(s, ps, m);
  SymTensor prop = me + vs_flow.lubrication + vs_flow.dashpot;
  if (root) prop += stress::solvent_stress_times_volume(volume);
  SymTensor indep_stress;
  for (const SymTensor& t : f.stress) indep_stress += t;
  indep_stress += vs_indep.lubrication;
  indep_stress += vs_indep.dashpot;

  std::vector<SymTensor> local = {prop, indep_stress};
  const BreakdownParts parts = breakdown ? breakdown_parts(s, ps, m, f, driven, me, vs_flow, root, volume)
                                         : BreakdownParts{};
  local.insert(local.end(), parts.proportional.begin(), parts.proportional.end());
  local.insert(local.end(), parts.independent.begin(), parts.independent.end());
  const std::vector<SymTensor> g = stress::finish(comm_, local, volume);
  mo.seconds_stress = MPI_Wtime() - t2;

  if (drive.control == Control::stress) {
    if (!(g[0].xy > 0.0))
      throw RunFailure("stress control: the rate-proportional shear stress is not positive (" +
                       std::to_string(g[0].xy) + "); the resistance is not dissipative");
    mo.rate = (drive.target - g[1].xy) / g[0].xy;  // docs/method.md section 6
  } else {
    mo.rate = drive.target;
  }
  if (!std::isfinite(mo.rate)) throw RunFailure("velocity solve: the shear rate is not finite");
  mo.shear_stress = mo.rate * g[0].xy + g[1].xy;

  mo.u.resize(s.size());
  mo.w.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    mo.u[i] = indep.u[i] + mo.rate * flow.u[i];
    mo.w[i] = indep.w[i] + mo.rate * flow.w[i];
  }
  if (breakdown) *breakdown = combine(parts, f.names, g, mo.rate);
  return mo;
}

}  // namespace jamflow::dynamics
