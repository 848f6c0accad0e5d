#include "jamflow/stress/stress.hpp"

#include <cmath>
#include <stdexcept>

namespace jamflow::stress {

// Each pair's whole stresslet is added on one rank, the one that owns its particle i
// (PairState::counted_here): the sum over ranks counts every pair once, and a pair cut by the
// decomposition is evaluated once, not on both ranks. (The per-particle attribution of
// docs/method.md section 8 -- a_i/a_s of a contact xF to i -- only matters for per-particle stresses, which
// these sums are not.)

VelocityStress velocity_stress(const ParticleStore& s, const std::vector<pairs::PairState>& ps,
                               const std::vector<Vec3>& u, const std::vector<Vec3>& w, double affine_rate,
                               const pairs::InteractionModel& m) {
  VelocityStress out;
  const Vec3 omega_inf = LeesEdwards::affine_angular_velocity(affine_rate);
  for (const auto& p : ps) {
    if (!p.counted_here(s.n_owned)) continue;
    if (p.lubricated) {
      const auto st = interactions::velocity_stresslet(p.coef, p.n, u[p.i], w[p.i], u[p.j], w[p.j], m.lubrication,
                                                       m.rotational);
      out.lubrication += st.si + st.sj;
    } else if (p.contact) {
      // Dashpot force on i from the full relative motion (non-affine + affine), docs/method.md sections 3.3 and 8.2:
      // only i's block rows are needed.
      const Vec3 du_aff = LeesEdwards::affine_relative_velocity(p.r, affine_rate);
      const auto f = interactions::resistive_forces(p.blocks(interactions::BlockRows::of_i), u[p.i], w[p.i] + omega_inf,
                                                    u[p.j] + du_aff, w[p.j] + omega_inf);
      out.dashpot += interactions::pair_force_stress(p.r, f.fi);
    }
  }
  return out;
}

SymTensor strain_stress(const ParticleStore& s, const std::vector<pairs::PairState>& ps,
                        const pairs::InteractionModel& m) {
  SymTensor acc;
  const SymTensor e = pairs::unit_strain_rate();
  for (const auto& p : ps) {
    if (!p.lubricated || !p.counted_here(s.n_owned)) continue;
    const auto st = interactions::strain_stresslet(p.coef, p.n, e, m.lubrication);
    acc += st.si + st.sj;
  }
  return acc;
}

SymTensor solvent_stress_times_volume(double volume) {
  // 2 eta0 E with eta0 = 1/(6 pi) in internal units (resistances per 6 pi eta0).
  return (2.0 * volume / (6.0 * M_PI)) * pairs::unit_strain_rate();
}

std::vector<SymTensor> finish(MPI_Comm comm, const std::vector<SymTensor>& local, double volume) {
  std::vector<double> buf, out(6 * local.size());
  for (const auto& t : local)
    for (double v : t.as_array()) buf.push_back(v);
  MPI_Allreduce(buf.data(), out.data(), static_cast<int>(buf.size()), MPI_DOUBLE, MPI_SUM, comm);
  // sigma/sigma0 = 6 pi sigma[F0/a^2]  (docs/conventions.md)
  const double scale = 6.0 * M_PI / volume;
  std::vector<SymTensor> res(local.size());
  for (std::size_t k = 0; k < local.size(); ++k) {
    const double* v = out.data() + 6 * k;
    res[k] = SymTensor{v[0], v[1], v[2], v[3], v[4], v[5]};
    res[k] *= scale;
  }
  return res;
}

SymTensor StressBreakdown::total() const {
  SymTensor t;
  for (const auto& part : parts) t += part;
  return t;
}

const SymTensor& StressBreakdown::at(std::string_view name) const {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return parts.at(c);
  throw std::out_of_range("stress breakdown: no part named '" + std::string(name) + "'");
}

SymTensor finish(MPI_Comm comm, const SymTensor& local, double volume) {
  return finish(comm, std::vector<SymTensor>{local}, volume)[0];
}

}  // namespace jamflow::stress
