// Tests of the lubrication kernels against the coefficient table of method 2.2, the Jeffrey &
// Onishi (1984) dimensional resistance tensors, the Reynolds squeeze-film law, conservation laws,
// symmetry/positivity of the pair matrix and pair-relabelling invariance.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "jamflow/interactions/contact.hpp"
#include "jamflow/interactions/lubrication.hpp"

namespace ji = jamflow::interactions;
using jamflow::SymTensor;
using jamflow::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

void expect_vec_near(const Vec3& a, const Vec3& b, double tol, const char* what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

void expect_sym_near(const SymTensor& a, const SymTensor& b, double tol, const char* what) {
  const auto x = a.as_array(), y = b.as_array();
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(x[k], y[k], tol) << what << " component " << k;
}

Vec3 unit(const Vec3& v) { return v / jamflow::norm(v); }

Vec3 random_vec(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  return {d(rng), d(rng), d(rng)};
}

SymTensor random_traceless(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  SymTensor e{d(rng), d(rng), d(rng), d(rng), d(rng), 0.0};
  e.zz = -e.xx - e.yy;
  return e;
}

// ---- Independent Jeffrey & Onishi (1984) leading-order resistance tensors (dimensional). ----
// Nondimensional leading forms (JO 1984 section 3-5, as corrected by Townsend 2018):
//   X11A = g1/xi,  -(1/2)(1+l) X12A = g1/xi,  Y11A = g2A L,  -(1/2)(1+l) Y12A = g2A L,
//   Y11B = g2B L,  -(1/4)(1+l)^2 Y12B = g2B L,  Y11C = g2C L,  Y12C = g4C L,  L = ln(1/xi),
// the 22 and 21 functions from X(l) <-> X(1/l) (sign change for B), and the dimensional
// prefactors 3 pi mu (a_a+a_b) (A), pi mu (a_a+a_b)^2 (B), pi mu (a_a+a_b)^3 (C).
struct JOPair {
  double mu, a1, a2, xi;
  double l() const { return a2 / a1; }
};

double jo_g1(double l) { return 2.0 * l * l / std::pow(1 + l, 3); }
double jo_g2A(double l) { return 4.0 * l * (2 + l + 2 * l * l) / (15.0 * std::pow(1 + l, 3)); }
double jo_g2B(double l) { return -l * (4 + l) / (5.0 * std::pow(1 + l, 2)); }
double jo_g2C(double l) { return 2.0 * l / (5.0 * (1 + l)); }
double jo_g4C(double l) { return 4.0 * l * l / (5.0 * std::pow(1 + l, 4)); }

// Returns F1, T1, F2, T2 exerted by the fluid on the spheres, for velocities (U1,W1,U2,W2).
std::array<Vec3, 4> jo_forces(const JOPair& s, const Vec3& d, const Vec3& U1, const Vec3& W1, const Vec3& U2,
                              const Vec3& W2) {
  const double l = s.l(), L = std::log(1.0 / s.xi);
  const double x11a = jo_g1(l) / s.xi, x12a = -2.0 / (1 + l) * jo_g1(l) / s.xi;
  const double x22a = jo_g1(1 / l) / s.xi;  // X22A(l) = X11A(1/l); X21A = X12A by reciprocity
  const double y11a = jo_g2A(l) * L, y12a = -2.0 / (1 + l) * jo_g2A(l) * L, y22a = jo_g2A(1 / l) * L;
  const double y11b = jo_g2B(l) * L, y12b = -4.0 / ((1 + l) * (1 + l)) * jo_g2B(l) * L;
  const double y22b = -jo_g2B(1 / l) * L, y21b = 4.0 / ((1 + 1 / l) * (1 + 1 / l)) * jo_g2B(1 / l) * L;
  const double y11c = jo_g2C(l) * L, y12c = jo_g4C(l) * L, y22c = jo_g2C(1 / l) * L;
  const double a11 = 3 * kPi * s.mu * 2 * s.a1, a12 = 3 * kPi * s.mu * (s.a1 + s.a2), a22 = 3 * kPi * s.mu * 2 * s.a2;
  const double b11 = kPi * s.mu * 4 * s.a1 * s.a1, b12 = kPi * s.mu * std::pow(s.a1 + s.a2, 2),
               b22 = kPi * s.mu * 4 * s.a2 * s.a2;
  const double c11 = kPi * s.mu * 8 * std::pow(s.a1, 3), c12 = kPi * s.mu * std::pow(s.a1 + s.a2, 3),
               c22 = kPi * s.mu * 8 * std::pow(s.a2, 3);
  auto A = [&](double x, double y, const Vec3& u) {
    return x * jamflow::dot(d, u) * d + y * (u - jamflow::dot(d, u) * d);
  };
  auto C = [&](double y, const Vec3& w) { return y * (w - jamflow::dot(d, w) * d); };
  // B^{ab}_{ij} = Y^B eps_ijk d_k: (B u) = Y u x d;  Btilde^{ab} = B^{ba T}: (Btilde w) = Y_ba d x w.
  const Vec3 F1 = -(A(a11 * x11a, a11 * y11a, U1) + A(a12 * x12a, a12 * y12a, U2) + b11 * y11b * jamflow::cross(d, W1) +
                    b12 * y21b * jamflow::cross(d, W2));
  const Vec3 F2 = -(A(a12 * x12a, a12 * y12a, U1) + A(a22 * x22a, a22 * y22a, U2) + b12 * y12b * jamflow::cross(d, W1) +
                    b22 * y22b * jamflow::cross(d, W2));
  const Vec3 T1 = -(b11 * y11b * jamflow::cross(U1, d) + b12 * y12b * jamflow::cross(U2, d) + C(c11 * y11c, W1) +
                    C(c12 * y12c, W2));
  const Vec3 T2 = -(b12 * y21b * jamflow::cross(U1, d) + b22 * y22b * jamflow::cross(U2, d) + C(c12 * y12c, W1) +
                    C(c22 * y22c, W2));
  return {F1, T1, F2, T2};
}

using Mat12 = std::array<std::array<double, 12>, 12>;

Mat12 assemble(const ji::PairBlocks& b) {
  Mat12 m{};
  const ji::Block6* blocks[2][2] = {{&b.ii, &b.ij}, {&b.ji, &b.jj}};
  for (int I = 0; I < 2; ++I)
    for (int J = 0; J < 2; ++J)
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) m[6 * I + r][6 * J + c] = (*blocks[I][J])[r * 6 + c];
  return m;
}

// Cyclic Jacobi eigenvalue iteration for a symmetric matrix (test-only, independent of the code).
std::array<double, 12> jacobi_eigenvalues(Mat12 a) {
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0.0;
    for (int p = 0; p < 12; ++p)
      for (int q = p + 1; q < 12; ++q) off += a[p][q] * a[p][q];
    if (off < 1e-30) break;
    for (int p = 0; p < 12; ++p)
      for (int q = p + 1; q < 12; ++q) {
        if (std::fabs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 12; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 12; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
      }
  }
  std::array<double, 12> ev{};
  for (int k = 0; k < 12; ++k) ev[k] = a[k][k];
  return ev;
}

ji::ResistanceCoefficients scaled_at(double ai, double aj, double h, double delta = 1e-3) {
  return ji::scale(ji::bare_coefficients(ai, aj), ji::lubrication_factors(h, delta));
}

}  // namespace

TEST(LubricationCoefficients, EqualSpheresMatchTable) {
  const auto c = ji::bare_coefficients(1.0, 1.0);
  const double tol = 1e-14;
  auto expect4 = [&](const std::array<double, 4>& v, std::array<double, 4> ref, const char* name) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(v[k], ref[k], tol) << name << "[" << k << "]";
  };
  expect4(c.XA, {.25, -.25, -.25, .25}, "XA");
  expect4(c.YA, {1. / 6, -1. / 6, -1. / 6, 1. / 6}, "YA");
  expect4(c.YB, {-1. / 6, 1. / 6, -1. / 6, 1. / 6}, "YB");
  expect4(c.YC, {4. / 15, 1. / 15, 1. / 15, 4. / 15}, "YC");
  expect4(c.XG, {.25, -.25, .25, -.25}, "XG");
  expect4(c.YG, {1. / 12, -1. / 12, 1. / 12, -1. / 12}, "YG");
  expect4(c.YH, {1. / 30, 2. / 15, 2. / 15, 1. / 30}, "YH");
  expect4(c.XM, {1. / 6, 1. / 6, 1. / 6, 1. / 6}, "XM");
  expect4(c.YM, {2. / 15, 1. / 30, 1. / 30, 2. / 15}, "YM");
}

TEST(LubricationCoefficients, BidisperseMatchTableToPrintedDigits) {
  const auto c = ji::bare_coefficients(1.0, 1.4);
  const double tol = 0.6e-6;  // table printed to 6 decimals
  auto expect4 = [&](const std::array<double, 4>& v, std::array<double, 4> ref, const char* name) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(v[k], ref[k], tol) << name << "[" << k << "]";
  };
  expect4(c.XA, {.283565, -.283565, -.283565, .283565}, "XA");
  expect4(c.YA, {.197685, -.197685, -.197685, .197685}, "YA");
  expect4(c.YB, {-.175, .175, -.299444, .299444}, "YB");
  expect4(c.YC, {.311111, .108889, .108889, .609778}, "YC");
  expect4(c.XG, {.283565, -.283565, .396991, -.396991}, "XG");
  expect4(c.YG, {.110185, -.110185, .127037, -.127037}, "YG");
  expect4(c.YH, {.019444, .245, .190556, .114333}, "YH");
  expect4(c.XM, {.189043, .264660, .264660, .370525}, "XM");
  expect4(c.YM, {.200926, .063519, .063519, .241370}, "YM");
}

TEST(LubricationCoefficients, RejectsNonPositiveRadii) {
  EXPECT_THROW(ji::bare_coefficients(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(ji::bare_coefficients(1.0, -1.0), std::invalid_argument);
}

TEST(LubricationFactors, RegularisedSqueezeAndLog) {
  const auto f = ji::lubrication_factors(0.049, 1e-3);
  EXPECT_NEAR(f.x, 20.0, 1e-12);
  EXPECT_NEAR(f.y, std::log(20.0), 1e-12);
  const auto far = ji::lubrication_factors(1.5, 1e-3);  // L1 < 1 -> no log term
  EXPECT_DOUBLE_EQ(far.y, 0.0);
  EXPECT_THROW(ji::lubrication_factors(-0.01, 1e-3), std::invalid_argument);
  EXPECT_TRUE(ji::lubrication_active(0.3, 0.5));
  EXPECT_FALSE(ji::lubrication_active(0.0, 0.5));
  EXPECT_FALSE(ji::lubrication_active(0.5, 0.5));
  EXPECT_DOUBLE_EQ(ji::lubrication_cutoff_gap(1.0, 1.4, 0.5), 0.5);
  // Size ratio 3: r_lub = a_s + g min(a) -> h_c = 2 g min / a_s = 2*0.5*1/4.
  EXPECT_DOUBLE_EQ(ji::lubrication_cutoff_gap(1.0, 3.0, 0.5), 0.25);
}

// Reynolds squeeze film between two spheres (e.g. Kim & Karrila 1991, sec. 9.3):
// F = 6 pi mu (a1 a2/(a1+a2))^2 V / eps for surface gap eps and approach speed V.
TEST(LubricationBlocks, ReynoldsSqueezeForce) {
  for (double a2 : {1.0, 1.4, 2.5}) {
    const double a1 = 1.0, h = 1e-3;
    const double eps = h * (a1 + a2) / 2.0;  // surface gap
    const Vec3 n = unit({0.3, -0.5, 0.8});
    const double V = 0.7;
    const auto b = ji::pair_resistance(scaled_at(a1, a2, h, 0.0), n, ji::LubricationModel::normal);
    const auto f = ji::resistive_forces(b, V * n, {}, {}, {});  // i moves towards j
    const double a_red = a1 * a2 / (a1 + a2);
    const double reynolds = a_red * a_red * V / eps;  // per 6 pi mu
    expect_vec_near(f.fi, -reynolds * n, 1e-9 * reynolds, "squeeze force on i");
    expect_vec_near(f.fj, reynolds * n, 1e-9 * reynolds, "squeeze force on j");
  }
}

TEST(LubricationBlocks, MatchJeffreyOnishiDimensionalTensors) {
  std::mt19937 rng(7);
  for (double a2 : {1.0, 1.4, 0.6}) {
    const JOPair s{0.83, 1.0, a2, 0.02};
    const Vec3 n = unit(random_vec(rng));
    const Vec3 U1 = random_vec(rng), W1 = random_vec(rng), U2 = random_vec(rng), W2 = random_vec(rng);
    const auto jo = jo_forces(s, n, U1, W1, U2, W2);
    const auto b = ji::pair_resistance(scaled_at(s.a1, s.a2, s.xi, 0.0), n, ji::LubricationModel::tangential);
    const auto f = ji::resistive_forces(b, U1, W1, U2, W2);
    const double to_internal = 1.0 / (6.0 * kPi * s.mu);
    expect_vec_near(f.fi, to_internal * jo[0], 1e-12, "F1");
    expect_vec_near(f.ti, to_internal * jo[1], 1e-12, "T1");
    expect_vec_near(f.fj, to_internal * jo[2], 1e-12, "F2");
    expect_vec_near(f.tj, to_internal * jo[3], 1e-12, "T2");
  }
}

TEST(LubricationBlocks, ForcesConserveMomentumForUnequalRadii) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const double ai = 1.0, aj = (trial % 2) ? 1.4 : 2.3;
    const Vec3 n = unit(random_vec(rng));
    const auto b = ji::pair_resistance(scaled_at(ai, aj, 0.01), n, ji::LubricationModel::tangential);
    const auto f = ji::resistive_forces(b, random_vec(rng), random_vec(rng), random_vec(rng), random_vec(rng));
    expect_vec_near(f.fi + f.fj, {}, 1e-12, "F_i + F_j");
    // A rigid translation of the pair produces no force (XA11 = -XA12, YA11 = -YA12).
    const Vec3 v = random_vec(rng);
    const auto g = ji::resistive_forces(b, v, {}, v, {});
    expect_vec_near(g.fi, {}, 1e-12, "rigid translation F_i");
    expect_vec_near(g.fj, {}, 1e-12, "rigid translation F_j");
  }
}

TEST(LubricationBlocks, PairMatrixSymmetricAndPositiveSemiDefinite) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 30; ++trial) {
    const double aj = 0.5 + 2.0 * (trial / 30.0);
    const double h = 1e-4 + 0.4 * (trial % 5) / 5.0;
    const Vec3 n = unit(random_vec(rng));
    for (auto model : {ji::LubricationModel::normal, ji::LubricationModel::tangential}) {
      const auto b = ji::pair_resistance(scaled_at(1.0, aj, h), n, model);
      const Mat12 m = assemble(b);
      for (int r = 0; r < 12; ++r)
        for (int c = 0; c < 12; ++c) ASSERT_NEAR(m[r][c], m[c][r], 1e-13) << r << "," << c;
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) ASSERT_DOUBLE_EQ(b.ji[r * 6 + c], b.ij[c * 6 + r]);
      double scale = 0.0;
      for (int r = 0; r < 12; ++r) scale = std::fmax(scale, std::fabs(m[r][r]));
      for (double ev : jacobi_eigenvalues(m)) EXPECT_GE(ev, -1e-12 * scale) << "aj=" << aj << " h=" << h;
    }
  }
}

TEST(LubricationBlocks, DashpotBlocksPositiveSemiDefinite) {
  ji::ContactParams p{1e4, 5e3, 1.0, 1e-3, 1e-3};
  const auto b = ji::pair_resistance(ji::scale(ji::bare_coefficients(1.0, 1.4), ji::dashpot_factors(p)),
                                     unit({1, 2, 3}), ji::LubricationModel::tangential);
  const Mat12 m = assemble(b);
  for (double ev : jacobi_eigenvalues(m)) EXPECT_GE(ev, -1e-10);
}

TEST(LubricationBlocks, NormalModelHasNoTangentialTerms) {
  const Vec3 n = unit({1, 1, 0});
  const auto b = ji::pair_resistance(scaled_at(1.0, 1.4, 0.01), n, ji::LubricationModel::normal);
  const Vec3 t = unit({1, -1, 0});
  const auto f = ji::resistive_forces(b, t, {0, 0, 1}, -t, {0, 0, -1});
  expect_vec_near(f.fi, {}, 1e-15, "tangential motion, normal model");
  expect_vec_near(f.ti, {}, 1e-15, "torque, normal model");
  const auto none = ji::pair_resistance(scaled_at(1.0, 1.4, 0.01), n, ji::LubricationModel::none);
  for (double x : none.ii) EXPECT_EQ(x, 0.0);
}

// A rank computes only the block rows of its owned particle: those rows must be the full
// pair's, bit for bit, and the others zero.
TEST(LubricationBlocks, RowSubsetsAreThoseOfTheFullPair) {
  const Vec3 n = unit({0.3, -1.0, 0.7});
  for (auto model : {ji::LubricationModel::normal, ji::LubricationModel::tangential}) {
    const auto c = scaled_at(1.0, 1.4, 0.02);
    const auto full = ji::pair_resistance(c, n, model);
    const auto of_i = ji::pair_resistance(c, n, model, ji::BlockRows::of_i);
    const auto of_j = ji::pair_resistance(c, n, model, ji::BlockRows::of_j);
    for (int k = 0; k < 36; ++k) {
      EXPECT_EQ(of_i.ii[k], full.ii[k]);
      EXPECT_EQ(of_i.ij[k], full.ij[k]);
      EXPECT_EQ(of_i.ji[k], 0.0);
      EXPECT_EQ(of_i.jj[k], 0.0);
      EXPECT_EQ(of_j.ji[k], full.ji[k]);
      EXPECT_EQ(of_j.jj[k], full.jj[k]);
      EXPECT_EQ(of_j.ii[k], 0.0);
      EXPECT_EQ(of_j.ij[k], 0.0);
    }
  }
}

// Relabelling the pair (i <-> j, n -> -n) must describe the same physics.
TEST(LubricationBlocks, InvariantUnderPairRelabelling) {
  std::mt19937 rng(5);
  const double ai = 1.0, aj = 1.4, h = 0.03;
  const Vec3 n = unit(random_vec(rng));
  const Vec3 ui = random_vec(rng), wi = random_vec(rng), uj = random_vec(rng), wj = random_vec(rng);
  const SymTensor E = random_traceless(rng);
  const auto m = ji::LubricationModel::tangential;
  const auto c = scaled_at(ai, aj, h), cs = scaled_at(aj, ai, h);
  const auto f = ji::resistive_forces(ji::pair_resistance(c, n, m), ui, wi, uj, wj);
  const auto g = ji::resistive_forces(ji::pair_resistance(cs, -n, m), uj, wj, ui, wi);
  expect_vec_near(f.fi, g.fj, 1e-12, "F_i");
  expect_vec_near(f.ti, g.tj, 1e-12, "T_i");
  expect_vec_near(f.fj, g.fi, 1e-12, "F_j");
  expect_vec_near(f.tj, g.ti, 1e-12, "T_j");
  const auto fe = ji::flow_driven(c, n, E, m), ge = ji::flow_driven(cs, -n, E, m);
  expect_vec_near(fe.fi, ge.fj, 1e-12, "F^E_i");
  expect_vec_near(fe.ti, ge.tj, 1e-12, "T^E_i");
  expect_vec_near(fe.fj, ge.fi, 1e-12, "F^E_j");
  for (auto conv : {ji::RotationalStresslet::jeffrey_yh, ji::RotationalStresslet::lfdem_ym}) {
    const auto s = ji::velocity_stresslet(c, n, ui, wi, uj, wj, m, conv);
    const auto t = ji::velocity_stresslet(cs, -n, uj, wj, ui, wi, m, conv);
    expect_sym_near(s.si, t.sj, 1e-12, "S^GU_i");
    expect_sym_near(s.sj, t.si, 1e-12, "S^GU_j");
  }
  const auto se = ji::strain_stresslet(c, n, E, m), te = ji::strain_stresslet(cs, -n, E, m);
  expect_sym_near(se.si, te.sj, 1e-12, "S^ME_i");
  expect_sym_near(se.sj, te.si, 1e-12, "S^ME_j");
}

// Two spheres at contact distance (r = a_s) held at rest in a pure straining flow have zero
// relative surface velocity, so the singular squeeze/shear force and torque must cancel:
// -R_FU (-E.x) + R_FE:E = 0 (this fixes the sign and the 11+21 sums of F^E, T^E).
TEST(FlowDriven, SpheresAtRestInStrainFeelNoSingularForce) {
  std::mt19937 rng(17);
  for (double aj : {1.0, 1.4, 0.7}) {
    for (auto model : {ji::LubricationModel::normal, ji::LubricationModel::tangential}) {
      const double ai = 1.0;
      const Vec3 n = unit(random_vec(rng));
      const Vec3 xi = random_vec(rng), xj = xi + (ai + aj) * n;
      const SymTensor E = random_traceless(rng);
      const auto c = scaled_at(ai, aj, 0.02);
      const auto drag = ji::resistive_forces(ji::pair_resistance(c, n, model), -ji::contract(E, xi), {},
                                             -ji::contract(E, xj), {});
      const auto fe = ji::flow_driven(c, n, E, model);
      expect_vec_near(drag.fi + fe.fi, {}, 1e-11, "F_i");
      expect_vec_near(drag.fj + fe.fj, {}, 1e-11, "F_j");
      expect_vec_near(drag.ti + fe.ti, {}, 1e-11, "T_i");
      expect_vec_near(drag.tj + fe.tj, {}, 1e-11, "T_j");
    }
  }
}

TEST(FlowDriven, ExtensionAlongLineOfCentresPullsPairTogether) {
  // Affine separation (E with n.E.n > 0, u = 0) is resisted: force on i along +n, on j along -n.
  const Vec3 n{1, 0, 0};
  const SymTensor E{1.0, 0, 0, -0.5, 0, -0.5};
  const auto fe = ji::flow_driven(scaled_at(1.0, 1.4, 0.01), n, E, ji::LubricationModel::tangential);
  EXPECT_GT(fe.fi.x, 0.0);
  EXPECT_LT(fe.fj.x, 0.0);
  expect_vec_near(fe.fi + fe.fj, {}, 1e-12, "F^E momentum");
}

// Near contact the lubrication stresslets of a pair equal the force dipole of its lubrication
// force: S_i + S_j = sym(r (x) F_i) with r = a_s n. This is exact for the leading terms with the
// Jeffrey (1992) Y^H rotation coefficient, and fails with the LF_DEM Y^M choice.
TEST(Stresslet, PairStressletEqualsForceDipoleAtContact) {
  std::mt19937 rng(23);
  for (double aj : {1.0, 1.4, 2.0}) {
    const double ai = 1.0;
    const Vec3 n = unit(random_vec(rng));
    const Vec3 r = (ai + aj) * n;
    const auto m = ji::LubricationModel::tangential;
    const auto c = scaled_at(ai, aj, 0.01);
    const Vec3 ui = random_vec(rng), wi = random_vec(rng), uj = random_vec(rng), wj = random_vec(rng);
    const auto f = ji::resistive_forces(ji::pair_resistance(c, n, m), ui, wi, uj, wj);
    const auto s = ji::velocity_stresslet(c, n, ui, wi, uj, wj, m);
    expect_sym_near(s.si + s.sj, jamflow::sym_outer(r, f.fi), 1e-11, "GU dipole");
    const SymTensor E = random_traceless(rng);
    const auto fe = ji::flow_driven(c, n, E, m);
    const auto se = ji::strain_stresslet(c, n, E, m);
    expect_sym_near(se.si + se.sj, jamflow::sym_outer(r, fe.fi), 1e-11, "ME dipole");
  }
}

TEST(Stresslet, RotationConventionSwitchesYHandYM) {
  // Equal spheres, i rotating about an axis normal to n: S_i = -Y11 R(w), R = 2 sym(n (x) (w x n)).
  const Vec3 n{1, 0, 0}, w{0, 0, 1};
  const auto c = ji::bare_coefficients(1.0, 1.0);  // unit factors
  const auto m = ji::LubricationModel::tangential;
  const auto yh = ji::velocity_stresslet(c, n, {}, w, {}, {}, m, ji::RotationalStresslet::jeffrey_yh);
  const auto ym = ji::velocity_stresslet(c, n, {}, w, {}, {}, m, ji::RotationalStresslet::lfdem_ym);
  // w x n = (0,1,0): R has xy = 1.
  EXPECT_NEAR(yh.si.xy, -1.0 / 30.0, 1e-15);
  EXPECT_NEAR(ym.si.xy, -2.0 / 15.0, 1e-15);
  EXPECT_NEAR(yh.sj.xy, -2.0 / 15.0, 1e-15);  // YH21 = 2/15
  EXPECT_NEAR(ym.sj.xy, -1.0 / 30.0, 1e-15);  // YM21 = 1/30
}

TEST(Stresslet, ShearedPairGivesPositiveViscosityContribution) {
  // Pair along the compressional axis of simple shear (x flow, y gradient): E = (1/2)(xy + yx).
  const Vec3 n = unit({1, -1, 0});
  const SymTensor E{0, 0.5, 0, 0, 0, 0};
  const auto s = ji::strain_stresslet(scaled_at(1.0, 1.0, 0.01), n, E, ji::LubricationModel::tangential);
  EXPECT_GT(s.si.xy + s.sj.xy, 0.0);
}
