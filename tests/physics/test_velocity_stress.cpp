// Velocities and stress of one configuration (N = 100 at phi = 0.60, with and without contacts)
// computed by the engine on 1, 2 or 3 ranks: right-hand side from pairs::evaluate_forces (flow at
// unit rate + contact springs + repulsion), R_FU u = F solved with PETSc, stress from the
// jamflow::stress sums. Reference: the same physics assembled serially on rank 0 by brute force
// over all pairs, solved with a dense Cholesky factorisation, and the Batchelor sums (method 7)
// written out here over the reference pairs.
#include <gtest/gtest.h>

#include <cmath>

#include "jamflow/pairs/kinds.hpp"
#include "physics_support.hpp"
#include "support/reference_solver_options.hpp"

namespace jamflow::physics_test {
namespace {

pairs::InteractionModel contact_model() {
  pairs::InteractionModel m;
  m.lubrication = interactions::LubricationModel::tangential;
  m.drag = 1.0;
  m.contact.mu = 1.0;
  m.contact.relaxation_time_n = 1e-3;
  m.set_normal_stiffness(1e4);  // kt = kt_ratio kn = 5e3
  m.repulsion = true;
  m.debye_length = 0.02;
  return m;
}

/// Contact book for the reference contacts: every contact starts (method 3.1); every second one
/// gets a tangential stretch inside the Coulomb cone (|kt_hat xi| = 0.6 mu F_n), sticking.
pairs::ContactBook make_contacts(const Configuration& c, const std::vector<ReferencePair>& ps,
                                 const pairs::InteractionModel& m) {
  pairs::ContactBook book;
  int k = 0;
  for (const auto& p : ps) {
    if (!p.contact) continue;
    interactions::ContactHistory h = interactions::start_contact(m.contact);
    if (k++ % 2 == 1) {
      const double ai = c.radius[p.i], aj = c.radius[p.j];
      Vec3 t = cross(p.n, Vec3{0.3, 0.9, -0.2});
      t = t / norm(t);
      const double fn = interactions::normal_spring_force(ai, aj, p.h, m.contact.kn);
      h.xi_t = (0.6 * m.contact.mu * fn / interactions::tangential_stiffness(ai, aj, m.contact.kt)) * t;
    }
    book.set({static_cast<GlobalId>(p.i), static_cast<GlobalId>(p.j)}, h);
  }
  return book;
}

// Unit-rate imposed flow (docs/conventions.md): U_inf = y e_x, Omega_inf = -1/2 e_z, E = (e_x e_y + e_y e_x)/2.
Vec3 affine_u(const Vec3& x) { return {x.y, 0.0, 0.0}; }
const Vec3 kAffineOmega{0.0, 0.0, -0.5};
SymTensor unit_strain() {
  SymTensor e;
  e.xy = 0.5;
  return e;
}

struct Reference {
  std::vector<double> rhs, velocity;                          // 6 per gid
  SymTensor lubrication, dashpot, strain, spring, repulsion;  // sigma0 units
};

void add6(std::vector<double>& v, std::size_t g, const Vec3& f, const Vec3& t) {
  for (int k = 0; k < 3; ++k) {
    v[6 * g + k] += f[k];
    v[6 * g + 3 + k] += t[k];
  }
}

Reference serial_reference(const Configuration& c, const std::vector<ReferencePair>& ps, const pairs::ContactBook& book,
                           const pairs::InteractionModel& m) {
  const std::size_t n = c.size();
  Reference ref;
  ref.rhs.assign(6 * n, 0.0);
  const SymTensor E = unit_strain();
  for (const auto& p : ps) {
    const double ai = c.radius[p.i], aj = c.radius[p.j];
    const Vec3 ui_inf = affine_u(c.position[p.i]), uj_inf = affine_u(c.position[p.i] + p.r);  // j's image
    if (p.lubricated) {                                                                       // R_FE:E (method 2.3)
      const auto f = interactions::flow_driven(p.coef, p.n, E, m.lubrication);
      add6(ref.rhs, p.i, f.fi, f.ti);
      add6(ref.rhs, p.j, f.fj, f.tj);
    }
    if (p.contact) {
      // The dashpot resists the full motion (method 3.3): its affine part -R_dash U_inf goes right.
      const auto d = interactions::resistive_forces(p.blocks, ui_inf, kAffineOmega, uj_inf, kAffineOmega);
      add6(ref.rhs, p.i, d.fi, d.ti);
      add6(ref.rhs, p.j, d.fj, d.tj);
      const auto s = interactions::spring_forces(ai, aj, p.h, p.n, *book.find({(GlobalId)p.i, (GlobalId)p.j}),
                                                 m.contact);
      add6(ref.rhs, p.i, s.fi, s.ti);
      add6(ref.rhs, p.j, s.fj, s.tj);
      ref.spring += sym_outer(p.r, s.fi);  // Batchelor r x F, split a_i/a_s + a_j/a_s = 1 (method 7)
    }
    if (p.repulsive) {
      const Vec3 fi = interactions::repulsion_force_on_i(ai, aj, p.gap, m.debye_length, p.n);
      add6(ref.rhs, p.i, fi, {});
      add6(ref.rhs, p.j, -fi, {});
      ref.repulsion += sym_outer(p.r, fi);
    }
  }
  ref.velocity = dense_cholesky_solve(dense_from_blocks(reference_blocks(c, ps, m.drag), n), ref.rhs);
  auto u = [&](std::size_t g) { return Vec3{ref.velocity[6 * g], ref.velocity[6 * g + 1], ref.velocity[6 * g + 2]}; };
  auto w = [&](std::size_t g) {
    return Vec3{ref.velocity[6 * g + 3], ref.velocity[6 * g + 4], ref.velocity[6 * g + 5]};
  };
  for (const auto& p : ps) {
    if (p.lubricated) {
      const auto s = interactions::velocity_stresslet(p.coef, p.n, u(p.i), w(p.i), u(p.j), w(p.j), m.lubrication,
                                                      m.rotational);
      ref.lubrication += s.si + s.sj;
      const auto se = interactions::strain_stresslet(p.coef, p.n, E, m.lubrication);
      ref.strain += se.si + se.sj;
    }
    if (p.contact) {
      const Vec3 ui_inf = affine_u(c.position[p.i]), uj_inf = affine_u(c.position[p.i] + p.r);
      const auto d = interactions::resistive_forces(p.blocks, u(p.i) + ui_inf, w(p.i) + kAffineOmega, u(p.j) + uj_inf,
                                                    w(p.j) + kAffineOmega);
      ref.dashpot += sym_outer(p.r, d.fi);
    }
  }
  // sigma / sigma0 = 6 pi (1/V) sum (docs/conventions.md)
  const double scale = 6.0 * M_PI / c.box.volume();
  for (SymTensor* t : {&ref.lubrication, &ref.dashpot, &ref.strain, &ref.spring, &ref.repulsion}) *t *= scale;
  return ref;
}

void expect_tensor_near(const SymTensor& got, const SymTensor& want, double tol, const char* what) {
  const auto g = got.as_array(), w = want.as_array();
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(g[k], w[k], tol) << what << " component " << k;
}

class VelocityAndStress : public ::testing::TestWithParam<double> {};

TEST_P(VelocityAndStress, AgreeWithSerialDenseSolve) {
  const double compression = GetParam();
  const Configuration config = compressed_configuration(100, 0.60, compression, 11);
  const auto model = contact_model();
  const auto ref_pairs = reference_pairs(config, model);  // every rank: cheap, and defines the contacts
  std::size_t n_contacts = 0;
  for (const auto& p : ref_pairs) n_contacts += p.contact;
  RecordProperty("contacts", static_cast<int>(n_contacts));
  if (compression < 1.0)
    ASSERT_GE(n_contacts, 4u) << "compression should create contacts";
  else
    ASSERT_EQ(n_contacts, 0u);

  DistributedSystem sys(config, model);
  sys.contacts = make_contacts(config, ref_pairs, model);
  const auto forces = pairs::evaluate_forces(sys.store, sys.pairs, sys.contacts, model);
  std::vector<double> rhs(6 * sys.store.n_owned);
  for (std::size_t k = 0; k < rhs.size(); ++k)
    rhs[k] = forces.flow[k] + forces.of("contact")[k] + forces.of("repulsion")[k];

  hydro::ResistanceSystem R(MPI_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-13));
  sys.assemble(R);
  std::vector<double> x(rhs.size(), 0.0);
  R.solve(rhs.data(), x.data(), 0);

  // Non-affine velocities on owned + ghost particles, then the engine's stress sums.
  std::vector<Vec3> u(sys.store.size()), w(sys.store.size());
  for (std::size_t i = 0; i < sys.store.n_owned; ++i) {
    u[i] = {x[6 * i], x[6 * i + 1], x[6 * i + 2]};
    w[i] = {x[6 * i + 3], x[6 * i + 4], x[6 * i + 5]};
  }
  sys.domain.forward(u);
  sys.domain.forward(w);
  const auto vs = stress::velocity_stress(sys.store, sys.pairs, u, w, 1.0, model);
  const auto sums = stress::finish(MPI_COMM_WORLD,
                                   {vs.lubrication, vs.dashpot, stress::strain_stress(sys.store, sys.pairs, model),
                                    forces.stress[pairs::index_of(forces.names, "contact")],
                                    forces.stress[pairs::index_of(forces.names, "repulsion")]},
                                   config.box.volume());

  const auto rhs_by_gid = gather_by_gid(sys.store, rhs, 6, config.size());
  const auto x_by_gid = gather_by_gid(sys.store, x, 6, config.size());
  if (comm_rank() != 0) return;
  const Reference ref = serial_reference(config, ref_pairs, sys.contacts, model);

  const double f_scale = max_abs(ref.rhs);
  for (std::size_t k = 0; k < ref.rhs.size(); ++k)
    ASSERT_NEAR(rhs_by_gid[k], ref.rhs[k], 1e-12 * f_scale) << "right-hand side, gid " << k / 6 << " dof " << k % 6;
  const double u_scale = max_abs(ref.velocity);
  ASSERT_GT(u_scale, 0.0);
  double worst = 0.0;
  for (std::size_t k = 0; k < ref.velocity.size(); ++k)
    worst = std::max(worst, std::fabs(x_by_gid[k] - ref.velocity[k]) / u_scale);
  EXPECT_LT(worst, 1e-6) << "largest velocity difference relative to max |u|";

  SymTensor total;
  for (const SymTensor* t : {&ref.lubrication, &ref.dashpot, &ref.strain, &ref.spring, &ref.repulsion}) total += *t;
  const double s_scale = max_abs(total);
  ASSERT_GT(s_scale, 0.0);
  // Velocity-dependent sums: solver tolerance; the others are exact sums (rounding only).
  expect_tensor_near(sums[0], ref.lubrication, 1e-6 * s_scale, "lubrication G:U + H:Omega");
  expect_tensor_near(sums[1], ref.dashpot, 1e-6 * s_scale, "dashpot r x F");
  expect_tensor_near(sums[2], ref.strain, 1e-12 * s_scale, "lubrication M:E");
  expect_tensor_near(sums[3], ref.spring, 1e-12 * s_scale, "spring r x F");
  expect_tensor_near(sums[4], ref.repulsion, 1e-12 * s_scale, "repulsion r x F");
  if (compression < 1.0) {
    EXPECT_GT(max_abs(ref.spring), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Configurations, VelocityAndStress, ::testing::Values(1.0, 0.99), [](const auto& info) {
  return info.param < 1.0 ? std::string("with_contacts") : std::string("no_contacts");
});

}  // namespace
}  // namespace jamflow::physics_test
