// Two-sphere lubrication through the ASSEMBLED system: a 2-particle configuration goes through
// pairs::evaluate_pairs -> hydro::assemble_resistance -> ResistanceSystem::multiply, and the
// resulting forces and torques are compared with the leading-order two-sphere resistance functions
// of Jeffrey & Onishi, J. Fluid Mech. 139, 261 (1984) (JO), written out here from the paper's
// lambda-functions and symmetry relations (not from the code's coefficient table), regularised as in
// lfdem-method.md section 2.1: 1/xi -> L1 = 1/(h + delta), ln(1/xi) -> L2 = ln L1.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "jamflow/hydro/assembly.hpp"
#include "jamflow/hydro/resistance_system.hpp"
#include "jamflow/pairs/pair_state.hpp"

namespace jamflow {
namespace {

using interactions::LubricationModel;

// ---- Jeffrey & Onishi (1984), leading singular terms, lambda = a_j / a_i --------------------
// JO eqs. for X^A_11 (g1), Y^A_11 (g2), Y^B_11 (g2), Y^C_11 (g2) and Y^C_12 (g4).
double g1_xa(double l) { return 2.0 * l * l / std::pow(1.0 + l, 3); }
double g2_ya(double l) { return (4.0 / 15.0) * l * (2.0 + l + 2.0 * l * l) / std::pow(1.0 + l, 3); }
double g2_yb(double l) { return -0.2 * l * (4.0 + l) / std::pow(1.0 + l, 2); }
double g2_yc(double l) { return 0.4 * l / (1.0 + l); }
double g4_yc(double l) { return 0.8 * l * l / std::pow(1.0 + l, 4); }

// Dimensionless JO resistance functions of the pair (sphere 1 = i, sphere 2 = j), leading order:
//   X^A_12 = -(2/(1+l)) X^A_11 singular part, Y^A_12 likewise, Y^B_12 = -(4/(1+l)^2) g2_YB,
//   and the 2-indexed functions from JO's relations X_22(l) = X_11(1/l), Y^B_22(l) = -Y^B_11(1/l),
//   Y^B_21(l) = -Y^B_12(1/l), Y^C_21 = Y^C_12.
struct JeffreyOnishi {
  double xa11, xa12, xa22, ya11, ya12, ya22, yb11, yb12, yb21, yb22, yc11, yc12, yc22;
};

JeffreyOnishi jeffrey_onishi(double ai, double aj, double h, double delta) {
  const double l = aj / ai, il = 1.0 / l;
  const double L1 = 1.0 / (h + delta), L2 = std::log(L1);  // method 2.1 (L1 > 1 for h < 0.5)
  JeffreyOnishi f;
  f.xa11 = g1_xa(l) * L1;
  f.xa12 = -(2.0 / (1.0 + l)) * g1_xa(l) * L1;
  f.xa22 = g1_xa(il) * L1;
  f.ya11 = g2_ya(l) * L2;
  f.ya12 = -(2.0 / (1.0 + l)) * g2_ya(l) * L2;
  f.ya22 = g2_ya(il) * L2;
  f.yb11 = g2_yb(l) * L2;
  f.yb12 = -(4.0 / ((1.0 + l) * (1.0 + l))) * g2_yb(l) * L2;
  f.yb21 = (4.0 / ((1.0 + il) * (1.0 + il))) * g2_yb(il) * L2;  // = -Y^B_12(1/l)
  f.yb22 = -g2_yb(il) * L2;
  f.yc11 = g2_yc(l) * L2;
  f.yc12 = g4_yc(l) * L2;
  f.yc22 = g2_yc(il) * L2;
  return f;
}

struct Motion {
  Vec3 ui, wi, uj, wj;
};
struct Loads {
  Vec3 fi, ti, fj, tj;
};

Vec3 tangential(const Vec3& v, const Vec3& n) { return v - dot(v, n) * n; }

// JO eq. (1.2)-type grand resistance relation, per 6 pi mu:
//   F_a = -sum_b [A^{ab} u_b + Btilde^{ab} w_b],  T_a = -sum_b [B^{ab} u_b + C^{ab} w_b],
// A^{ab} = ((a_a+a_b)/2)(X^A nn + Y^A (I-nn)),  B^{ab}_{kl} = ((a_a+a_b)^2/6) Y^B eps_klm n_m,
// Btilde^{ab} = (B^{ba})^T,  C^{ab} = ((a_a+a_b)^3/6) Y^C (I-nn) (X^C omitted: not singular).
// With eps.n:  B u = b (u x n),  B^T w = b (n x w).
Loads expected_loads(double ai, double aj, double h, double delta, const Vec3& n, const Motion& m,
                     LubricationModel model) {
  const JeffreyOnishi f = jeffrey_onishi(ai, aj, h, delta);
  const double s11 = 2.0 * ai, s12 = ai + aj, s22 = 2.0 * aj;  // a_a + a_b
  auto A = [&](double sum, double xa, double ya, const Vec3& u) {
    const double yeff = model == LubricationModel::tangential ? ya : 0.0;
    return (0.5 * sum) * (xa * dot(u, n) * n + yeff * tangential(u, n));
  };
  Loads out;
  out.fi = -(A(s11, f.xa11, f.ya11, m.ui) + A(s12, f.xa12, f.ya12, m.uj));
  out.fj = -(A(s12, f.xa12, f.ya12, m.ui) + A(s22, f.xa22, f.ya22, m.uj));
  if (model != LubricationModel::tangential) return out;  // normal model: squeeze only
  const double b11 = s11 * s11 / 6.0 * f.yb11, b12 = s12 * s12 / 6.0 * f.yb12;
  const double b21 = s12 * s12 / 6.0 * f.yb21, b22 = s22 * s22 / 6.0 * f.yb22;
  const double c11 = s11 * s11 * s11 / 6.0 * f.yc11, c12 = s12 * s12 * s12 / 6.0 * f.yc12;
  const double c22 = s22 * s22 * s22 / 6.0 * f.yc22;
  // Btilde^{ab} w = b_{ba} (n x w)
  out.fi = out.fi - (b11 * cross(n, m.wi) + b21 * cross(n, m.wj));
  out.fj = out.fj - (b12 * cross(n, m.wi) + b22 * cross(n, m.wj));
  out.ti = -(b11 * cross(m.ui, n) + b12 * cross(m.uj, n) + c11 * tangential(m.wi, n) + c12 * tangential(m.wj, n));
  out.tj = -(b21 * cross(m.ui, n) + b22 * cross(m.uj, n) + c12 * tangential(m.wi, n) + c22 * tangential(m.wj, n));
  return out;
}

// The assembled two-particle system: R [u;w] through ResistanceSystem::multiply, minus the
// one-body drag (drag a, drag (4/3) a^3; method 2.4) subtracted analytically, with the sign
// F = -R_lub U.
class TwoSpheres {
 public:
  TwoSpheres(double ai, double aj, double h, const Vec3& n, const pairs::InteractionModel& model)
      : model_(model), le_(Box{60.0, 60.0, 60.0}) {
    const Vec3 xi{30.0, 30.0, 30.0};
    const Vec3 xj = xi + (0.5 * (ai + aj) * (2.0 + h)) * n;  // h = 2r/(a_i+a_j) - 2
    store_.push_back(0, ai, xi);
    store_.push_back(1, aj, xj);
    store_.n_owned = 2;
    list_ = {neighbour::Pair{0, 1}};
    in_matrix_ = {1};
    block_ = {0, 1};
    pairs_ = pairs::evaluate_pairs(le_, store_, list_, in_matrix_, model_);
    system_.set_structure(2, 0, hydro::block_structure(store_, list_, in_matrix_, block_));
    hydro::assemble_resistance(system_, store_, pairs_, block_, model_.drag);
  }

  const pairs::PairState& pair() const { return pairs_.at(0); }

  Loads lubrication_loads(const Motion& m) const {
    const std::vector<double> x = {m.ui.x, m.ui.y, m.ui.z, m.wi.x, m.wi.y, m.wi.z,
                                   m.uj.x, m.uj.y, m.uj.z, m.wj.x, m.wj.y, m.wj.z};
    std::vector<double> y(12, 0.0);
    system_.multiply(x.data(), y.data());
    const Vec3 u[2] = {m.ui, m.uj}, w[2] = {m.wi, m.wj};
    Vec3 f[2], t[2];
    for (int p = 0; p < 2; ++p) {
      const double a = store_.radius[p];
      const Vec3 drag_f = (model_.drag * a) * u[p];
      const Vec3 drag_t = (model_.drag * (4.0 / 3.0) * a * a * a) * w[p];
      f[p] = -(Vec3{y[6 * p], y[6 * p + 1], y[6 * p + 2]} - drag_f);
      t[p] = -(Vec3{y[6 * p + 3], y[6 * p + 4], y[6 * p + 5]} - drag_t);
    }
    return {f[0], t[0], f[1], t[1]};
  }

 private:
  pairs::InteractionModel model_;
  LeesEdwards le_;
  ParticleStore store_;
  std::vector<neighbour::Pair> list_;
  std::vector<char> in_matrix_;
  std::vector<std::int64_t> block_;
  std::vector<pairs::PairState> pairs_;
  hydro::ResistanceSystem system_{PETSC_COMM_SELF};
};

double max_abs(const Loads& l) {
  double m = 0.0;
  for (const Vec3* v : {&l.fi, &l.ti, &l.fj, &l.tj})
    for (int k = 0; k < 3; ++k) m = std::max(m, std::fabs((*v)[k]));
  return m;
}

double motion_scale(const Motion& m) {
  double s = 0.0;
  for (const Vec3* v : {&m.ui, &m.wi, &m.uj, &m.wj}) s = std::max(s, norm(*v));
  return s;
}

void expect_near(const Vec3& got, const Vec3& want, double tol, const char* what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], tol) << what << " component " << k;
}

pairs::InteractionModel model_with(LubricationModel lub, double drag) {
  pairs::InteractionModel m;
  m.lubrication = lub;
  m.regularisation = 1e-3;
  m.max_gap = 0.5;
  m.drag = drag;
  m.repulsion = false;
  return m;
}

const Vec3 kDirection = Vec3{0.3, -0.5, 0.81} / norm(Vec3{0.3, -0.5, 0.81});

// Unit tangents of kDirection.
Vec3 tangent1() {
  const Vec3 t = cross(kDirection, Vec3{0.0, 0.0, 1.0});
  return t / norm(t);
}
Vec3 tangent2() { return cross(kDirection, tangent1()); }

struct NamedMotion {
  const char* name;
  Motion m;
};

std::vector<NamedMotion> motions() {
  const Vec3 n = kDirection, t = tangent1(), s = tangent2();
  return {
      {"approach along n", {n, {}, -0.7 * n, {}}},
      {"common translation", {Vec3{0.3, -0.2, 0.1}, {}, Vec3{0.3, -0.2, 0.1}, {}}},
      {"sliding perpendicular to n", {t, {}, -0.6 * t, {}}},
      {"sliding along a second tangent", {0.4 * s, {}, -1.1 * s, {}}},
      {"rotation", {{}, t + 0.3 * n, {}, -0.5 * s + 0.8 * n}},
      {"general", {Vec3{0.2, -0.7, 0.4}, Vec3{-0.3, 0.5, 0.9}, Vec3{-0.6, 0.1, 0.25}, Vec3{0.45, -0.15, -0.35}}},
  };
}

struct PairCase {
  double ai, aj;
};

class PairResistance : public ::testing::TestWithParam<PairCase> {};

// Every gap 0 < h < 0.5, every motion, tangential lubrication: assembled = JO to 1e-10 relative.
TEST_P(PairResistance, AssembledSystemMatchesJeffreyOnishi) {
  const auto [ai, aj] = GetParam();
  const auto model = model_with(LubricationModel::tangential, 0.37);
  for (double h : {1e-4, 1e-3, 0.01, 0.05, 0.1, 0.25, 0.4, 0.49}) {
    const TwoSpheres sys(ai, aj, h, kDirection, model);
    ASSERT_TRUE(sys.pair().lubricated) << "h = " << h;
    ASSERT_NEAR(sys.pair().h, h, 1e-12);
    // Use the gap the code sees (rounding of the placed position), a 1e-15 effect.
    const double h_seen = sys.pair().h;
    for (const auto& [name, m] : motions()) {
      const Loads got = sys.lubrication_loads(m);
      const Loads want = expected_loads(ai, aj, h_seen, model.regularisation, kDirection, m, model.lubrication);
      // Relative to the loads' size, floored by the dominant scale L1 |v| (zero loads: common translation).
      const double tol = 1e-10 * std::max(max_abs(want), motion_scale(m) / (h_seen + model.regularisation));
      SCOPED_TRACE(::testing::Message() << "a_i=" << ai << " a_j=" << aj << " h=" << h << " motion: " << name);
      expect_near(got.fi, want.fi, tol, "F_i");
      expect_near(got.fj, want.fj, tol, "F_j");
      expect_near(got.ti, want.ti, tol, "T_i");
      expect_near(got.tj, want.tj, tol, "T_j");
    }
  }
}

// Normal model: squeeze (X^A) only, no torques, no shear forces.
TEST_P(PairResistance, NormalModelIsSqueezeOnly) {
  const auto [ai, aj] = GetParam();
  const auto model = model_with(LubricationModel::normal, 1.0);
  for (double h : {1e-3, 0.05, 0.3}) {
    const TwoSpheres sys(ai, aj, h, kDirection, model);
    for (const auto& [name, m] : motions()) {
      const Loads got = sys.lubrication_loads(m);
      const Loads want = expected_loads(ai, aj, sys.pair().h, model.regularisation, kDirection, m, model.lubrication);
      const double tol = 1e-10 * std::max(max_abs(want), motion_scale(m) / (sys.pair().h + model.regularisation));
      SCOPED_TRACE(::testing::Message() << "h=" << h << " motion: " << name);
      expect_near(got.fi, want.fi, tol, "F_i");
      expect_near(got.fj, want.fj, tol, "F_j");
      expect_near(got.ti, Vec3{}, tol, "T_i");
      expect_near(got.tj, Vec3{}, tol, "T_j");
    }
  }
}

// Momentum conservation: the lubrication force on i is minus the force on j for any motion,
// including unequal radii (JO: the singular X^A_11 and X^A_22 have the same magnitude a_i g1).
TEST_P(PairResistance, ForceOnIIsMinusForceOnJ) {
  const auto [ai, aj] = GetParam();
  const auto model = model_with(LubricationModel::tangential, 1.0);
  for (double h : {1e-4, 0.02, 0.2, 0.45}) {
    const TwoSpheres sys(ai, aj, h, kDirection, model);
    for (const auto& [name, m] : motions()) {
      const Loads got = sys.lubrication_loads(m);
      const double scale = std::max(norm(got.fi), motion_scale(m) / (sys.pair().h + model.regularisation));
      SCOPED_TRACE(::testing::Message() << "h=" << h << " motion: " << name);
      expect_near(got.fi + got.fj, Vec3{}, 1e-12 * scale, "F_i + F_j");
    }
  }
}

// Outside the cut-off gap the pair contributes nothing: R is the one-body drag alone.
TEST_P(PairResistance, NoLubricationBeyondTheCutOff) {
  const auto [ai, aj] = GetParam();
  const auto model = model_with(LubricationModel::tangential, 1.0);
  const TwoSpheres sys(ai, aj, 0.55, kDirection, model);
  EXPECT_FALSE(sys.pair().lubricated);
  for (const auto& [name, m] : motions()) {
    const Loads got = sys.lubrication_loads(m);
    EXPECT_EQ(max_abs(got), 0.0) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Radii, PairResistance,
                         ::testing::Values(PairCase{1.0, 1.0}, PairCase{1.0, 1.4}, PairCase{1.4, 1.0}),
                         [](const auto& info) {
                           return info.param.ai == info.param.aj  ? std::string("equal")
                                  : info.param.ai < info.param.aj ? std::string("small_first")
                                                                  : std::string("large_first");
                         });

}  // namespace
}  // namespace jamflow
