#pragma once
// Frictional contact: linear spring-dashpot with Coulomb friction (docs/method.md section 3;
// Mari, Seto, Morris, Denn, J. Rheol. 58, 1693 (2014); Cundall & Strack 1979 for the spring).
// Conventions as in lubrication.hpp: n from i to j, reduced gap h = 2r/(a_i+a_j) - 2 (contact for
// h <= 0), forces in F0, lengths in a. Unlike lubrication, the contact kernels take TOTAL
// velocities: dv = U_j - U_i including the Lees-Edwards offset (z_off dV_LE), computed by the caller,
// and total angular velocities Omega_i, Omega_j.
#include <cstdint>

#include "jamflow/geometry/vec3.hpp"
#include "jamflow/interactions/lubrication.hpp"

namespace jamflow::interactions {

/// Contact parameters (docs/method.md sections 3.2-3.4), in internal units (forces F0, times 6 pi eta0 a^2/F0).
struct ContactParams {
  double kn = 0.0;                  ///< normal spring constant, > 0
  double kt = 0.0;                  ///< tangential spring constant, >= 0
  double mu = 0.0;                  ///< Coulomb friction coefficient, >= 0 (0 = frictionless)
  double relaxation_time_n = 1e-3;  ///< tau_n of the normal dashpot; <= 0 means "use 1/delta"
  double delta = 1e-3;              ///< lubrication regularisation delta_r (lub_reduce_parameter), > 0
  double relaxation_time_t = -1.0;  ///< tau_t of the tangential dashpot; <= 0 means "use ln(1/delta)"
};

/// Throws std::invalid_argument naming the field and its allowed range.
void validate(const ContactParams& p);

/// Contact states as written in LF_DEM outputs (docs/method.md section 3.1).
enum class ContactState : std::uint8_t { none = 0, frictionless = 1, sticking = 2, sliding = 3 };

/// Per-contact history: tangential stretch xi_t (length units) and state. Keyed by the caller.
struct ContactHistory {
  Vec3 xi_t{};
  ContactState state = ContactState::none;
};

inline double arithmetic_mean_radius(double ai, double aj) { return 0.5 * (ai + aj); }

/// kn_hat = abar^2 kn (docs/method.md section 3.2), abar = (a_i+a_j)/2; F_n = kn_hat (-h).
inline double normal_stiffness(double ai, double aj, double kn) {
  const double abar = arithmetic_mean_radius(ai, aj);
  return abar * abar * kn;
}

/// kt_hat = abar kt (docs/method.md section 3.2); F_t = kt_hat xi_t (the stretch is not scaled).
inline double tangential_stiffness(double ai, double aj, double kt) { return arithmetic_mean_radius(ai, aj) * kt; }

/// Normal spring force F_n = abar^2 kn (-h) = abar kn xi_n with xi_n = a_i + a_j - r the overlap
/// (docs/method.md section 3.2). Positive = compressive (pushes i along -n and j along +n).
inline double normal_spring_force(double ai, double aj, double h, double kn) {
  return normal_stiffness(ai, aj, kn) * (-h);
}

/// v - (v.n) n.
inline Vec3 project_onto_tangent_plane(const Vec3& v, const Vec3& n) { return v - dot(v, n) * n; }

/// Relative velocity of j's contact point with respect to i's (docs/method.md section 3.2):
/// dv - (a_i Omega_i + a_j Omega_j) x n, with dv = U_j - U_i (+ z_off dV_LE), all TOTAL velocities.
inline Vec3 relative_surface_velocity(const Vec3& dv, const Vec3& omega_i, const Vec3& omega_j, double ai, double aj,
                                      const Vec3& n) {
  return dv - cross(ai * omega_i + aj * omega_j, n);
}

/// History of a contact that has just formed (docs/method.md section 3.1): zero stretch, sticking, or frictionless
/// when mu = 0.
inline ContactHistory start_contact(const ContactParams& p) {
  return {Vec3{}, p.mu > 0.0 ? ContactState::sticking : ContactState::frictionless};
}

/// Integrates the stretch (docs/method.md section 3.2): xi_t <- xi_t + Q(n) dv_surface dt, with n the direction
/// BEFORE the move. No friction law, no projection onto a new plane.
inline Vec3 integrate_stretch(const Vec3& xi_previous, const Vec3& dv, const Vec3& omega_i, const Vec3& omega_j,
                              double ai, double aj, const Vec3& n, double dt) {
  const Vec3 slip = project_onto_tangent_plane(relative_surface_velocity(dv, omega_i, omega_j, ai, aj, n), n);
  return xi_previous + dt * slip;
}

/// Coulomb law (docs/method.md section 3.4, friction_model 1 with mu_static = mu_dynamic): if |kt_hat xi_t| > mu F_n
/// (F_n = compressive spring force, only F_n > 0 gives friction) rescale xi_t so |F_t| = mu F_n and
/// mark sliding, else sticking. mu = 0: xi_t = 0, frictionless.
void apply_coulomb_law(ContactHistory& history, double normal_force, double ai, double aj, const ContactParams& p);

/// One full tangential update: integrate with n_old, project onto the plane of n_new (not rotated,
/// the length can shrink; docs/method.md section 3.2), then apply the Coulomb law with the normal spring force at the
/// new reduced gap h_new.
ContactHistory advance_contact(const ContactHistory& previous, const Vec3& dv, const Vec3& omega_i, const Vec3& omega_j,
                               double ai, double aj, const Vec3& n_old, const Vec3& n_new, double h_new, double dt,
                               const ContactParams& p);

/// Spring force and torque on i and j (docs/method.md section 3.2): F_i = -F_n n + kt_hat xi_t, F_j = -F_i,
/// t = n x (kt_hat xi_t), T_i = a_i t, T_j = a_j t (same sign for both).
inline PairForceTorque spring_forces(double ai, double aj, double h, const Vec3& n, const ContactHistory& history,
                                     const ContactParams& p) {
  const Vec3 ft = tangential_stiffness(ai, aj, p.kt) * history.xi_t;
  const Vec3 fi = (-normal_spring_force(ai, aj, h, p.kn)) * n + ft;
  const Vec3 t = cross(n, ft);
  return {fi, ai * t, -fi, aj * t};
}

/// Constant dashpot factors replacing L1, L2 (docs/method.md section 3.3): x = c_n = 4 kn tau_n (or 1/delta when
/// tau_n <= 0); y = c_t = 6 kt tau_t when tau_t > 0, else ln(1/delta); c_t = 0 for a frictionless
/// pair unless the lubrication model is tangential. Use with scale() and pair_resistance(...,
/// LubricationModel::tangential). The dashpot acts on FULL velocities (U, Omega, not U - U_inf);
/// the caller moves the affine part -R_dash U_inf to the right-hand side.
GapFactors dashpot_factors(const ContactParams& p, LubricationModel model = LubricationModel::tangential);

}  // namespace jamflow::interactions
