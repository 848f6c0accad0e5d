#include "jamflow/dynamics/velocity_solver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "jamflow/hydro/assembly.hpp"

namespace jamflow::dynamics {

namespace {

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
    if (x != 0.0) { local = 0; break; }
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
  return out;  // ResistanceSystem sorts and removes the images of one particle
}

}  // namespace

VelocitySolver::VelocitySolver(MPI_Comm comm, const std::string& prefix, const SolverSettings& settings)
    : comm_(comm), system_(comm, prefix) {
  system_.set_rtol(settings.rtol);
  system_.set_max_iterations(settings.max_iterations);
  system_.set_guess_depth(settings.guess_depth);
  system_.set_preconditioner_lag(settings.preconditioner_lag);
  system_.set_preconditioner(settings.preconditioner);
  overlap_width_ = settings.overlap_width;
}

void VelocitySolver::set_structure(const Domain& d, const ParticleStore& s, const std::vector<char>& in_matrix,
                                   bool renumbered) {
  const auto cols = hydro::block_structure(s, d.pairs(), in_matrix, d.block_index());
  system_.set_structure(static_cast<PetscInt>(s.n_owned), static_cast<PetscInt>(d.first_block()), cols,
                        overlap_blocks(d, s, overlap_width_));
  assembler_.prepare(system_, s, d.pairs(), in_matrix, d.block_index());
  // A rebuild may renumber the particles: old solutions are then no guesses.
  if (renumbered) system_.clear_warm_starts();
}

Motion VelocitySolver::solve(const Domain& d, const ParticleStore& s, const std::vector<pairs::PairState>& ps,
                             const pairs::ContactBook& contacts, const pairs::InteractionModel& m,
                             const ShearDrive& drive, double volume, stress::StressBreakdown* breakdown) {
  Motion mo;
  double t0 = MPI_Wtime();
  // Local work only: a failure here is agreed on before the collective assembly.
  const pairs::ForceTerms f = parallel::guarded(agreement_, parallel::Stage::assembly, [&] {
    assembler_.fill(s, ps, m.drag);
    return pairs::evaluate_forces(s, ps, contacts, m);
  });
  mo.seconds_local = MPI_Wtime() - t0;
  assembler_.submit(system_);
  const std::size_t n6 = 6 * s.n_owned;
  double t1 = MPI_Wtime();
  mo.seconds_assembly = t1 - t0;

  auto solve_slot = [&](const std::vector<double>& rhs, int slot) {
    std::vector<double> x(n6, 0.0);
    const auto st = system_.solve(rhs.data(), x.data(), slot);
    mo.cg_iterations += static_cast<int>(st.iterations);
    return x;
  };

  const bool need_split = drive.control == Control::stress || breakdown != nullptr;
  if (!need_split) {
    // Rate control, no stress needed: one solve of rate * flow + forces.
    std::vector<double> rhs = sum_terms({&f.contact, &f.repulsion, &f.attraction}, n6);
    for (std::size_t k = 0; k < n6; ++k) rhs[k] += drive.target * f.flow[k];
    Field v = to_field(d, s, solve_slot(rhs, 0));
    mo.seconds_solve = MPI_Wtime() - t1;
    mo.rate = drive.target;
    mo.u = std::move(v.u);
    mo.w = std::move(v.w);
    mo.shear_stress = std::numeric_limits<double>::quiet_NaN();
    return mo;
  }

  // Rate-proportional part (slot 0) and rate-independent part(s).
  Field flow = to_field(d, s, solve_slot(f.flow, 0));
  std::vector<Field> kinds;  // contact, repulsion, attraction (only with a breakdown)
  Field indep;
  if (breakdown) {
    int slot = 1;
    for (const auto* term : {&f.contact, &f.repulsion, &f.attraction}) {
      if (term->empty() || all_zero(comm_, *term)) {
        kinds.push_back(Field{std::vector<Vec3>(s.size()), std::vector<Vec3>(s.size())});
      } else {
        kinds.push_back(to_field(d, s, solve_slot(*term, slot)));
      }
      ++slot;
    }
    indep.u.assign(s.size(), Vec3{});
    indep.w.assign(s.size(), Vec3{});
    for (const auto& k : kinds)
      for (std::size_t i = 0; i < s.size(); ++i) {
        indep.u[i] += k.u[i];
        indep.w[i] += k.w[i];
      }
  } else {
    indep = to_field(d, s, solve_slot(sum_terms({&f.contact, &f.repulsion, &f.attraction}, n6), 1));
  }
  double t2 = MPI_Wtime();
  mo.seconds_solve = t2 - t1;

  // Stress of each part (docs/method.md sections 6, 8): sigma_xy = rate * S_prop + S_indep.
  const auto vs_flow = stress::velocity_stress(s, ps, flow.u, flow.w, 1.0, m);
  const auto vs_indep = stress::velocity_stress(s, ps, indep.u, indep.w, 0.0, m);
  SymTensor prop = stress::strain_stress(s, ps, m) + vs_flow.lubrication + vs_flow.dashpot;
  if (d.decomposition().rank() == 0) prop += stress::solvent_stress_times_volume(volume);
  const SymTensor spring = stress::spring_stress(s, ps, contacts, m);
  const SymTensor rep = stress::repulsion_stress(s, ps, m);
  const SymTensor att = stress::attraction_stress(s, ps, m);
  const SymTensor indep_stress = spring + rep + att + vs_indep.lubrication + vs_indep.dashpot;

  std::vector<SymTensor> local = {prop, indep_stress};
  if (breakdown) {
    const SymTensor ss = stress::strain_stress(s, ps, m);
    SymTensor hydro_unit = ss + vs_flow.lubrication;
    if (d.decomposition().rank() == 0) hydro_unit += stress::solvent_stress_times_volume(volume);
    const auto vs_c = stress::velocity_stress(s, ps, kinds[0].u, kinds[0].w, 0.0, m);
    const auto vs_r = stress::velocity_stress(s, ps, kinds[1].u, kinds[1].w, 0.0, m);
    const auto vs_a = stress::velocity_stress(s, ps, kinds[2].u, kinds[2].w, 0.0, m);
    local.push_back(hydro_unit);                                            // x rate
    local.push_back(vs_flow.dashpot);                                       // x rate (contact)
    local.push_back(spring + vs_c.lubrication + vs_c.dashpot + vs_r.dashpot + vs_a.dashpot);  // contact
    local.push_back(rep + vs_r.lubrication);                                // repulsion
    local.push_back(att + vs_a.lubrication);                                // attraction
  }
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
  if (breakdown) {
    breakdown->hydrodynamic = mo.rate * g[2];
    breakdown->contact = mo.rate * g[3] + g[4];
    breakdown->repulsion = g[5];
    breakdown->attraction = g[6];
  }
  return mo;
}

}  // namespace jamflow::dynamics
