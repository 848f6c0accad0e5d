// Contact kernels: spring law of method 3.2, Coulomb return mapping of method 3.4 (checked against
// the analytic stick-slip history and the friction cone), projection, dashpot factors of 3.3.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "jamflow/interactions/contact.hpp"

namespace ji = jamflow::interactions;
using jamflow::Vec3;

namespace {
Vec3 unit(const Vec3& v) { return v / jamflow::norm(v); }
}  // namespace

TEST(ContactSpring, NormalForceIsAbarKnTimesOverlap) {
  const double kn = 2000.0;
  // Two unit spheres: F_n = kn xi_n, and h = -xi_n/abar = -xi_n, so h = -0.01 is xi_n = 0.01.
  EXPECT_NEAR(ji::normal_spring_force(1.0, 1.0, -0.01, kn), kn * 0.01, 1e-9);
  // Unequal: r = a_s - xi_n, h = 2r/a_s - 2 = -xi_n/abar, F_n = abar kn xi_n.
  const double ai = 1.0, aj = 1.4, xi_n = 0.03, abar = 1.2;
  const double h = 2.0 * (ai + aj - xi_n) / (ai + aj) - 2.0;
  EXPECT_NEAR(ji::normal_spring_force(ai, aj, h, kn), abar * kn * xi_n, 1e-9);
}

TEST(ContactSpring, ForcesAndTorquesOfStretchedSpring) {
  const ji::ContactParams p{1000.0, 500.0, 1.0, 1e-3, 1e-3};
  const double ai = 1.0, aj = 1.4, h = -0.01;
  const Vec3 n{0, 0, 1};
  ji::ContactHistory hist{{0.001, 0, 0}, ji::ContactState::sticking};
  const auto f = ji::spring_forces(ai, aj, h, n, hist, p);
  const double fn = 1.2 * 1.2 * 1000.0 * 0.01, ft = 1.2 * 500.0 * 0.001;
  EXPECT_NEAR(f.fi.z, -fn, 1e-12);  // pushed away from j
  EXPECT_NEAR(f.fi.x, ft, 1e-12);   // dragged along j's relative surface displacement
  EXPECT_NEAR(f.fj.x, -ft, 1e-12);
  EXPECT_NEAR(f.fj.z, fn, 1e-12);
  // Torque: a n x F_t on both (n x e_x = e_y).
  EXPECT_NEAR(f.ti.y, ai * ft, 1e-12);
  EXPECT_NEAR(f.tj.y, aj * ft, 1e-12);
}

TEST(ContactSpring, SurfaceVelocityIncludesRotations) {
  // i spinning about z with n = e_x: its contact point a_i n moves with Omega x a_i n = a_i e_y,
  // so j's surface moves by -a_i e_y relative to i's.
  const Vec3 v = ji::relative_surface_velocity({}, {0, 0, 1}, {}, 2.0, 1.0, {1, 0, 0});
  EXPECT_NEAR(v.y, -2.0, 1e-15);
  // Both spheres rolling on each other without slip: Omega_i = -Omega_j a_j/a_i ... no slip means
  // a_i Omega_i + a_j Omega_j = 0.
  const Vec3 w = ji::relative_surface_velocity({}, {0, 0, 1.4}, {0, 0, -1.0}, 1.0, 1.4, {1, 0, 0});
  EXPECT_NEAR(jamflow::norm(w), 0.0, 1e-15);
}

// Imposed constant tangential slip at fixed overlap: |F_t| = kt_hat v t while below mu F_n
// (sticking), then exactly mu F_n (sliding); reversing re-sticks.
TEST(CoulombFriction, StickThenSlideThenResticks) {
  const ji::ContactParams p{1000.0, 500.0, 0.5, 1e-3, 1e-3};
  const double ai = 1.0, aj = 1.0, h = -0.02, dt = 1e-3, v = 0.3;
  const Vec3 n{0, 1, 0}, dv{v, 0, 0};
  const double fn = ji::normal_spring_force(ai, aj, h, p.kn), kt_hat = ji::tangential_stiffness(ai, aj, p.kt);
  const double limit = p.mu * fn;
  ji::ContactHistory hist = ji::start_contact(p);
  ASSERT_EQ(hist.state, ji::ContactState::sticking);
  bool slid = false;
  for (int k = 1; k <= 400; ++k) {
    hist = ji::advance_contact(hist, dv, {}, {}, ai, aj, n, n, h, dt, p);
    const double ft = kt_hat * jamflow::norm(hist.xi_t);
    const double elastic = kt_hat * v * dt * k;
    if (elastic <= limit * (1 - 1e-12)) {
      EXPECT_EQ(hist.state, ji::ContactState::sticking) << k;
      EXPECT_NEAR(ft, elastic, 1e-10) << k;
    } else if (elastic > limit * (1 + 1e-12)) {
      EXPECT_EQ(hist.state, ji::ContactState::sliding) << k;
      EXPECT_NEAR(ft, limit, 1e-12 * limit) << k;
      slid = true;
    }
  }
  ASSERT_TRUE(slid);
  // Reverse the motion: the stretch shrinks, so the contact sticks again.
  hist = ji::advance_contact(hist, -1.0 * dv, {}, {}, ai, aj, n, n, h, dt, p);
  EXPECT_EQ(hist.state, ji::ContactState::sticking);
  EXPECT_NEAR(kt_hat * jamflow::norm(hist.xi_t), limit - kt_hat * v * dt, 1e-10);
}

TEST(CoulombFriction, ConeNeverViolatedOverRandomMotions) {
  const ji::ContactParams p{2000.0, 1000.0, 1.0, 1e-3, 1e-3};
  const double ai = 1.0, aj = 1.4, dt = 1e-3;
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> d(-1.0, 1.0), gap(-0.05, -1e-4);
  Vec3 n = unit({1, 1, 1});
  ji::ContactHistory hist = ji::start_contact(p);
  int n_sliding = 0;
  for (int k = 0; k < 10000; ++k) {
    const Vec3 n_new = unit(n + 0.05 * Vec3{d(rng), d(rng), d(rng)});
    const double h = gap(rng);
    const Vec3 dv{3 * d(rng), 3 * d(rng), 3 * d(rng)}, wi{d(rng), d(rng), d(rng)}, wj{d(rng), d(rng), d(rng)};
    hist = ji::advance_contact(hist, dv, wi, wj, ai, aj, n, n_new, h, dt, p);
    n = n_new;
    const double ft = ji::tangential_stiffness(ai, aj, p.kt) * jamflow::norm(hist.xi_t);
    const double limit = p.mu * ji::normal_spring_force(ai, aj, h, p.kn);
    ASSERT_LE(ft, limit * (1 + 1e-12)) << "step " << k;
    ASSERT_NEAR(jamflow::dot(hist.xi_t, n), 0.0, 1e-14) << "step " << k;
    if (hist.state == ji::ContactState::sliding) ++n_sliding;
  }
  EXPECT_GT(n_sliding, 0);  // the sequence does exercise the return mapping
}

TEST(CoulombFriction, FrictionlessContactHasNoTangentialForce) {
  const ji::ContactParams p{1000.0, 500.0, 0.0, 1e-3, 1e-3};
  auto hist = ji::start_contact(p);
  EXPECT_EQ(hist.state, ji::ContactState::frictionless);
  hist = ji::advance_contact(hist, {1, 0, 0}, {}, {}, 1.0, 1.0, {0, 1, 0}, {0, 1, 0}, -0.01, 1e-2, p);
  EXPECT_EQ(hist.state, ji::ContactState::frictionless);
  EXPECT_EQ(jamflow::norm(hist.xi_t), 0.0);
}

TEST(ContactProjection, StretchStaysTangentAfterNormalRotates) {
  const Vec3 n_old{0, 0, 1};
  const Vec3 xi{0.01, 0.0, 0.0};
  const double angle = 0.2;
  const Vec3 n_new{std::sin(angle), 0.0, std::cos(angle)};
  const Vec3 projected = ji::project_onto_tangent_plane(xi, n_new);
  EXPECT_NEAR(jamflow::dot(projected, n_new), 0.0, 1e-16);
  // Projection, not rotation: the length shrinks by cos(angle).
  EXPECT_NEAR(jamflow::norm(projected), 0.01 * std::cos(angle), 1e-15);
  (void)n_old;
}

TEST(Dashpot, FactorsFollowMethodSection33) {
  const ji::ContactParams p{1000.0, 500.0, 1.0, 2e-3, 1e-3};
  const auto f = ji::dashpot_factors(p);
  EXPECT_NEAR(f.x, 4.0 * 1000.0 * 2e-3, 1e-12);
  EXPECT_NEAR(f.y, std::log(1000.0), 1e-12);
  // Equal unit spheres: XA11 = kn tau_n, so the overlap relaxes with time constant ~ tau_n.
  const auto c = ji::scale(ji::bare_coefficients(1.0, 1.0), f);
  EXPECT_NEAR(c.XA[0], 1000.0 * 2e-3, 1e-12);
  ji::ContactParams q = p;
  q.relaxation_time_n = -1.0;
  EXPECT_NEAR(ji::dashpot_factors(q).x, 1000.0, 1e-9);  // lubrication at contact, 1/delta
  q.mu = 0.0;
  EXPECT_EQ(ji::dashpot_factors(q, ji::LubricationModel::normal).y, 0.0);
  q.relaxation_time_t = 1e-3;
  EXPECT_NEAR(ji::dashpot_factors(q, ji::LubricationModel::tangential).y, 6.0 * 500.0 * 1e-3, 1e-12);
}

TEST(ContactParamsValidation, RejectsOutOfRange) {
  EXPECT_THROW(ji::validate(ji::ContactParams{0.0, 1.0, 1.0, 1e-3, 1e-3}), std::invalid_argument);
  EXPECT_THROW(ji::validate(ji::ContactParams{1.0, -1.0, 1.0, 1e-3, 1e-3}), std::invalid_argument);
  EXPECT_THROW(ji::validate(ji::ContactParams{1.0, 1.0, -0.1, 1e-3, 1e-3}), std::invalid_argument);
  EXPECT_THROW(ji::validate(ji::ContactParams{1.0, 1.0, 1.0, 1e-3, 0.0}), std::invalid_argument);
  EXPECT_NO_THROW(ji::validate(ji::ContactParams{1.0, 1.0, 1.0, 1e-3, 1e-3}));
}
