#pragma once
// Pairwise lubrication kernels: leading-order two-sphere resistance functions of
// Jeffrey & Onishi (1984) (A, B, C) and Jeffrey (1992) (G, H, M), regularised as in LF_DEM.
// Specification: docs/method.md sections 2.1-2.3 (resistances, forces)
// and 7 (stresslets). Formulas and sign conventions are collected in docs/interactions.md.
//
// Conventions (all kernels here):
//  * pair (i,j), n = unit vector from i to j (r = x_j - x_i, minimum image, from the caller);
//  * reduced gap h = 2r/(a_i+a_j) - 2;
//  * resistances are divided by 6 pi eta0 (one-body drag a_i, rotational (4/3) a_i^3), lengths in a;
//  * velocities are NON-AFFINE: u = U - U_inf(x), w = Omega - Omega_inf (the contact dashpot is the
//    exception, see contact.hpp);
//  * a particle's unknowns are ordered (U_x,U_y,U_z,Omega_x,Omega_y,Omega_z);
//  * coefficient 4-arrays are indexed [0]=11 (i on i), [1]=12, [2]=21, [3]=22 (j on j).
// Pure functions: no state, no boxes, no ranks.
#include <array>
#include <cmath>
#include <stdexcept>

#include "jamflow/geometry/vec3.hpp"

namespace jamflow::interactions {

/// Index of the (alpha,beta) entries in every 4-array of coefficients.
enum CoefficientIndex : int { k11 = 0, k12 = 1, k21 = 2, k22 = 3 };

/// Leading-order resistance coefficients of one pair, per 6 pi eta0 (docs/method.md section 2.2).
/// X-type (XA, XG, XM) multiply the squeeze factor L1, Y-type the log factor L2.
/// X^C is not singular and is omitted, as in LF_DEM.
struct ResistanceCoefficients {
  std::array<double, 4> XA{}, YA{}, YB{}, YC{}, XG{}, YG{}, YH{}, XM{}, YM{};
};

/// The bracketed coefficients of docs/method.md section 2.2 (before multiplication by L1/L2), for radii a_i, a_j.
/// Throws std::invalid_argument unless both radii are > 0.
ResistanceCoefficients bare_coefficients(double ai, double aj);

/// Gap factors: x multiplies the X-type coefficients, y the Y-type ones.
struct GapFactors {
  double x = 0.0, y = 0.0;
};

/// Regularised lubrication factors (docs/method.md section 2.1): L1 = 1/(h + delta), L2 = ln(L1) if L1 > 1 else 0.
/// delta = lub_reduce_parameter (LF_DEM default 1e-3). Precondition h + delta > 0 (throws otherwise).
/// Whether the pair is in lubrication range at all is decided by lubrication_active().
inline GapFactors lubrication_factors(double h, double delta) {
  const double shifted_gap = h + delta;
  if (!(shifted_gap > 0.0)) {
    throw std::invalid_argument("lubrication_factors: h + delta must be > 0");
  }
  const double l1 = 1.0 / shifted_gap;
  return {l1, l1 > 1.0 ? std::log(l1) : 0.0};
}

/// Lubrication acts only for 0 < h < max_gap (docs/method.md section 2.1; it is switched off abruptly at both ends).
inline bool lubrication_active(double h, double max_gap) { return h > 0.0 && h < max_gap; }

/// Reduced-gap cut-off of lubrication for radii a_i, a_j and lub_max_gap g (docs/method.md section 2.1):
/// r_lub = (2+g) abar when 0.5 < a_i/a_j < 2 (i.e. h < g), otherwise a_s + g min(a_i,a_j),
/// i.e. h < 2 g min(a_i,a_j)/a_s.
inline double lubrication_cutoff_gap(double ai, double aj, double max_gap) {
  const double ratio = ai / aj;
  if (ratio > 0.5 && ratio < 2.0) return max_gap;
  return 2.0 * max_gap * std::fmin(ai, aj) / (ai + aj);
}

/// Multiplies X-type coefficients by f.x and Y-type ones by f.y (docs/method.md section 2.2).
inline ResistanceCoefficients scale(const ResistanceCoefficients& c, GapFactors f) {
  ResistanceCoefficients s = c;
  for (int k = 0; k < 4; ++k) {
    s.XA[k] *= f.x;
    s.XG[k] *= f.x;
    s.XM[k] *= f.x;
    s.YA[k] *= f.y;
    s.YB[k] *= f.y;
    s.YC[k] *= f.y;
    s.YG[k] *= f.y;
    s.YH[k] *= f.y;
    s.YM[k] *= f.y;
  }
  return s;
}

/// lubrication_model of docs/method.md section 2.1: none; normal = squeeze (X terms) only, no torques;
/// tangential = squeeze + shear + pump (X and Y terms).
enum class LubricationModel { none, normal, tangential };

/// Row-major 6x6 block: rows (F_x,F_y,F_z,T_x,T_y,T_z), columns (U_x,U_y,U_z,W_x,W_y,W_z).
using Block6 = std::array<double, 36>;

/// Resistance blocks of one pair:
///   [F_i;T_i] = -(ii [u_i;w_i] + ij [u_j;w_j]),  [F_j;T_j] = -(ji [u_i;w_i] + jj [u_j;w_j]).
/// ii, jj are symmetric and ji = ij^T, so the 12x12 pair matrix is symmetric (and PSD).
struct PairBlocks {
  Block6 ii{}, ij{}, ji{}, jj{};
};

/// Force and torque on both particles of a pair.
struct PairForceTorque {
  Vec3 fi, ti, fj, tj;
};

namespace detail {

// A^{ab} = XA P + YA Q  (docs/method.md section 2.3), written into the force/velocity quadrant.
inline void put_translation(Block6& m, double xa, double ya, const Vec3& n) {
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l)
      m[k * 6 + l] = (k == l ? ya : 0.0) + (xa - ya) * (n[k] * n[l]);  // bracketed: bitwise symmetric
}

// C^{ab} = YC Q (docs/method.md section 2.3), torque/rotation quadrant.
inline void put_rotation(Block6& m, double yc, const Vec3& n) {
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) m[(k + 3) * 6 + l + 3] = yc * ((k == l ? 1.0 : 0.0) - n[k] * n[l]);
}

// The antisymmetric matrix b eps_klm n_m: (E u)_k = b (u x n)_k.
inline std::array<double, 9> levi_civita_n(double b, const Vec3& n) {
  return {0.0, b * n.z, -b * n.y, -b * n.z, 0.0, b * n.x, b * n.y, -b * n.x, 0.0};
}

// B^{ab} = YB_ab eps.n in the torque/translation quadrant, and Btilde = (B^{ba})^T in the
// force/rotation quadrant (docs/method.md section 2.3: Btilde^{ab} = B^{ba T}).
inline void put_coupling(Block6& m, double yb_torque, double yb_force_transposed, const Vec3& n) {
  const auto b = levi_civita_n(yb_torque, n);
  const auto bt = levi_civita_n(yb_force_transposed, n);
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      m[(k + 3) * 6 + l] = b[k * 3 + l];
      m[k * 6 + l + 3] = bt[l * 3 + k];
    }
}

inline void fill_block(Block6& m, double xa, double ya, double yb_torque, double yb_force_t, double yc, const Vec3& n,
                       bool with_tangential) {
  m.fill(0.0);
  put_translation(m, xa, with_tangential ? ya : 0.0, n);
  if (with_tangential) {
    put_coupling(m, yb_torque, yb_force_t, n);
    put_rotation(m, yc, n);
  }
}

inline SymTensor scaled(double s, const SymTensor& t) { return s * t; }

// W(u) = n(x)u + u(x)n - 2 (n.u) nn   (docs/method.md section 8.1)
inline SymTensor shear_mode(const Vec3& n, const Vec3& u) {
  return 2.0 * sym_outer(n, u) + scaled(-2.0 * dot(n, u), sym_outer(n, n));
}

// R(w) = n(x)(w x n) + (w x n)(x)n   (docs/method.md section 8.1)
inline SymTensor rotation_mode(const Vec3& n, const Vec3& w) { return 2.0 * sym_outer(n, cross(w, n)); }

}  // namespace detail

/// Which block rows of a pair are wanted: a rank needs only the rows of its owned particles
/// (a pair cut by the decomposition has one), and the force on i needs only i's rows.
enum class BlockRows { both, of_i, of_j };

/// The resistance blocks of docs/method.md section 2.3 / 2.4 for scaled coefficients c and direction n (i -> j).
/// Model none gives zero blocks; normal keeps XA P only. Rows not asked for stay zero.
inline PairBlocks pair_resistance(const ResistanceCoefficients& c, const Vec3& n, LubricationModel model,
                                  BlockRows rows = BlockRows::both) {
  PairBlocks b;
  if (model == LubricationModel::none) return b;
  const bool tangential = (model == LubricationModel::tangential);
  // Block (a,b): A^{ab}, B^{ab} in the torque rows, (B^{ba})^T in the force rows, C^{ab}.
  if (rows != BlockRows::of_j) {
    detail::fill_block(b.ii, c.XA[k11], c.YA[k11], c.YB[k11], c.YB[k11], c.YC[k11], n, tangential);
    detail::fill_block(b.ij, c.XA[k12], c.YA[k12], c.YB[k12], c.YB[k21], c.YC[k12], n, tangential);
  }
  if (rows != BlockRows::of_i) {
    detail::fill_block(b.ji, c.XA[k21], c.YA[k21], c.YB[k21], c.YB[k12], c.YC[k21], n, tangential);
    detail::fill_block(b.jj, c.XA[k22], c.YA[k22], c.YB[k22], c.YB[k22], c.YC[k22], n, tangential);
  }
  return b;
}

/// y = m [u; w] (force part in .first, torque part in .second).
inline std::array<Vec3, 2> apply_block(const Block6& m, const Vec3& u, const Vec3& w) {
  const double v[6] = {u.x, u.y, u.z, w.x, w.y, w.z};
  double y[6];
  for (int k = 0; k < 6; ++k) {
    double s = 0.0;
    for (int l = 0; l < 6; ++l) s += m[k * 6 + l] * v[l];
    y[k] = s;
  }
  return {Vec3{y[0], y[1], y[2]}, Vec3{y[3], y[4], y[5]}};
}

/// Resistive force/torque -(R_FU [u;w]) of a pair for the given velocities (docs/method.md section 2.3).
inline PairForceTorque resistive_forces(const PairBlocks& b, const Vec3& ui, const Vec3& wi, const Vec3& uj,
                                        const Vec3& wj) {
  const auto a = apply_block(b.ii, ui, wi), c = apply_block(b.ij, uj, wj);
  const auto d = apply_block(b.ji, ui, wi), e = apply_block(b.jj, uj, wj);
  return {-(a[0] + c[0]), -(a[1] + c[1]), -(d[0] + e[0]), -(d[1] + e[1])};
}

/// e = E.n for a symmetric tensor E.
inline Vec3 contract(const SymTensor& E, const Vec3& n) {
  return {E.xx * n.x + E.xy * n.y + E.xz * n.z, E.xy * n.x + E.yy * n.y + E.yz * n.z,
          E.xz * n.x + E.yz * n.y + E.zz * n.z};
}

/// Flow-driven force/torque R_FE:E (docs/method.md section 2.3, F^E and T^E), with e = E.n and s = n.E.n.
/// E is the imposed rate of strain (traceless). Positive sign: this is ADDED to the right-hand side.
inline PairForceTorque flow_driven(const ResistanceCoefficients& c, const Vec3& n, const SymTensor& E,
                                   LubricationModel model) {
  PairForceTorque f;
  if (model == LubricationModel::none) return f;
  const Vec3 e = contract(E, n);
  const double s = dot(n, e);
  // The sums 11+21 (12+22) come from Gtilde^{ab} = G^{ba} (docs/method.md section 2.3).
  const double xg_i = c.XG[k11] + c.XG[k21], xg_j = c.XG[k12] + c.XG[k22];
  if (model == LubricationModel::normal) {
    f.fi = (xg_i * s) * n;
    f.fj = (xg_j * s) * n;
    return f;
  }
  const double yg_i = c.YG[k11] + c.YG[k21], yg_j = c.YG[k12] + c.YG[k22];
  const double yh_i = c.YH[k11] + c.YH[k21], yh_j = c.YH[k12] + c.YH[k22];
  const Vec3 nxe = cross(n, e);
  f.fi = ((xg_i - 2.0 * yg_i) * s) * n + (2.0 * yg_i) * e;
  f.fj = ((xg_j - 2.0 * yg_j) * s) * n + (2.0 * yg_j) * e;
  f.ti = (2.0 * yh_i) * nxe;
  f.tj = (2.0 * yh_j) * nxe;
  return f;
}

/// Stresslets of the two particles of a pair (internal units: per 6 pi eta0, lengths in a).
struct PairStresslet {
  SymTensor si, sj;
};

/// Coefficient of the rotation term of the GU stresslet (docs/method.md section 8.1): Jeffrey (1992) has Y^H
/// (textbook, default); LF_DEM at 00fa7cc0 uses the Y^M arrays (a quirk, kept for comparison).
enum class RotationalStresslet { jeffrey_yh, lfdem_ym };

/// "GU" stresslet -R_SU [u;w] (docs/method.md section 8.1) of a pair for non-affine velocities:
///   S_i = -(XG11 n.u_i + XG12 n.u_j) nn - (YG11 W(u_i) + YG12 W(u_j)) - (Y*11 R(w_i) + Y*12 R(w_j)),
/// S_j likewise with 21 and 22. Not traceless (no trace removal, as in LF_DEM).
inline PairStresslet velocity_stresslet(const ResistanceCoefficients& c, const Vec3& n, Vec3 ui, Vec3 wi, Vec3 uj,
                                        Vec3 wj, LubricationModel model,
                                        RotationalStresslet conv = RotationalStresslet::jeffrey_yh) {
  PairStresslet s;
  if (model == LubricationModel::none) return s;
  const SymTensor P = sym_outer(n, n);
  const double nui = dot(n, ui), nuj = dot(n, uj);
  s.si = detail::scaled(-(c.XG[k11] * nui + c.XG[k12] * nuj), P);
  s.sj = detail::scaled(-(c.XG[k21] * nui + c.XG[k22] * nuj), P);
  if (model == LubricationModel::normal) return s;
  const SymTensor Wi = detail::shear_mode(n, ui), Wj = detail::shear_mode(n, uj);
  const SymTensor Ri = detail::rotation_mode(n, wi), Rj = detail::rotation_mode(n, wj);
  const auto& Y = (conv == RotationalStresslet::jeffrey_yh) ? c.YH : c.YM;
  s.si += detail::scaled(-c.YG[k11], Wi) + detail::scaled(-c.YG[k12], Wj) + detail::scaled(-Y[k11], Ri) +
          detail::scaled(-Y[k12], Rj);
  s.sj += detail::scaled(-c.YG[k21], Wi) + detail::scaled(-c.YG[k22], Wj) + detail::scaled(-Y[k21], Ri) +
          detail::scaled(-Y[k22], Rj);
  return s;
}

/// "ME" stresslet R_SE:E (docs/method.md section 8.1), with s = n.E.n and e = E.n:
///   S_i = (3/2)(XM11+XM12) s nn + (YM11+YM12)(n(x)e + e(x)n - 2 s nn), S_j with 21+22.
inline PairStresslet strain_stresslet(const ResistanceCoefficients& c, const Vec3& n, const SymTensor& E,
                                      LubricationModel model) {
  PairStresslet s;
  if (model == LubricationModel::none) return s;
  const Vec3 e = contract(E, n);
  const double sn = dot(n, e);
  const SymTensor P = sym_outer(n, n);
  s.si = detail::scaled(1.5 * (c.XM[k11] + c.XM[k12]) * sn, P);
  s.sj = detail::scaled(1.5 * (c.XM[k21] + c.XM[k22]) * sn, P);
  if (model == LubricationModel::normal) return s;
  const SymTensor shear = 2.0 * sym_outer(n, e) + detail::scaled(-2.0 * sn, P);
  s.si += detail::scaled(c.YM[k11] + c.YM[k12], shear);
  s.sj += detail::scaled(c.YM[k21] + c.YM[k22], shear);
  return s;
}

}  // namespace jamflow::interactions
