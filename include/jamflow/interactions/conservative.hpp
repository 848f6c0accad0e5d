#pragma once
// Conservative central pair forces: electrostatic-like repulsion (docs/method.md section 4.1) and the
// van der Waals attraction of Singh et al. PRL 2019 ("Simulations" and Supplement Fig. S1),
// plus the xF stress helpers (docs/method.md section 8.2). Forces in F0, lengths in a.
// Gaps here are SURFACE gaps delta = r - (a_i + a_j), not reduced gaps.
// Sign conventions: magnitudes are positive for the force's own sense (repulsion pushes apart,
// attraction pulls together); the *_on_i helpers give the vector force on i (j gets minus it).
#include <cmath>
#include <stdexcept>

#include "jamflow/geometry/vec3.hpp"

namespace jamflow::interactions {

/// a_red = a_i a_j / (a_i + a_j)  (= 1/2 for two unit spheres).
inline double reduced_radius(double ai, double aj) { return ai * aj / (ai + aj); }

/// Harmonic mean radius abar_h = 2 a_i a_j / (a_i + a_j) = 2 a_red (Singh et al. 2019, after Russel 1992).
inline double harmonic_mean_radius(double ai, double aj) { return 2.0 * reduced_radius(ai, aj); }

/// Repulsion magnitude (docs/method.md section 4.1): F_R = a_red exp(-delta/lambda) for delta > 0, a_red for
/// delta <= 0 (constant at overlap; the contact spring takes over). In units of F0 (the
/// `repulsion` amplitude). Positive = repulsive. Throws unless debye_length > 0.
inline double repulsion_magnitude(double ai, double aj, double delta, double debye_length) {
  if (!(debye_length > 0.0)) throw std::invalid_argument("repulsion_magnitude: debye_length must be > 0");
  const double a_red = reduced_radius(ai, aj);
  return delta > 0.0 ? a_red * std::exp(-delta / debye_length) : a_red;
}

/// Repulsive force on i (along -n; n from i to j). j gets the opposite.
inline Vec3 repulsion_force_on_i(double ai, double aj, double delta, double debye_length, const Vec3& n) {
  return (-repulsion_magnitude(ai, aj, delta, debye_length)) * n;
}

/// Parameters of the van der Waals attraction (Singh et al. 2019).
struct AttractionParams {
  double contact_force = 0.0;  ///< F_A of the paper: F_A(0)/F_R(0), >= 0 (0 switches the force off)
  double smoothing = 0.1;      ///< H / abar_h (paper: H = 0.1 abar_h), > 0
  double cutoff = 1.0;         ///< cut-off surface gap h_c / abar_h, > 0 (the scene's default)
};

/// Throws std::invalid_argument naming the field and its allowed range.
void validate(const AttractionParams& p);

/// Hamaker constant A of the pair, in F0 a, chosen so that the unshifted paper profile
/// A abar_h / (12 (h^2 + H^2)) has F_A(0) = contact_force * a_red: A = 12 H^2 contact_force a_red / abar_h.
inline double hamaker_constant(double ai, double aj, const AttractionParams& p) {
  const double abar = harmonic_mean_radius(ai, aj), H = p.smoothing * abar;
  return 12.0 * H * H * p.contact_force * reduced_radius(ai, aj) / abar;
}

/// Attraction magnitude (positive = attractive), surface gap delta (docs/interactions.md):
///   g(h) = H^2/(h^2 + H^2), H = smoothing abar_h, h_c = cutoff abar_h,
///   F_A(h) = contact_force a_red (g(h) - g(h_c)) / (1 - g(h_c))   for 0 < h < h_c,
///   F_A = contact_force a_red for h <= 0, 0 for h >= h_c.
/// This is the paper's A abar/(12(h^2+H^2)) with A set by contact_force, shifted to vanish at the
/// cut-off and rescaled to keep the contact value: continuous everywhere, monotone in h.
inline double attraction_magnitude(double ai, double aj, double delta, const AttractionParams& p) {
  if (p.contact_force == 0.0) return 0.0;
  const double abar = harmonic_mean_radius(ai, aj);
  const double contact_value = p.contact_force * reduced_radius(ai, aj);
  if (delta <= 0.0) return contact_value;
  const double hc = p.cutoff * abar;
  if (delta >= hc) return 0.0;
  const double H2 = p.smoothing * abar * p.smoothing * abar;
  const double g = H2 / (delta * delta + H2), gc = H2 / (hc * hc + H2);
  return contact_value * (g - gc) / (1.0 - gc);
}

/// Attractive force on i (along +n, towards j). j gets the opposite.
inline Vec3 attraction_force_on_i(double ai, double aj, double delta, const AttractionParams& p, const Vec3& n) {
  return attraction_magnitude(ai, aj, delta, p) * n;
}

/// xF stresslet of a central (or any) pair force (docs/method.md section 8.2): sym(r (x) F_i) with r = x_j - x_i and
/// F_i the force on i. In F0 a (sum and divide by V for F0/a^2). A repulsive pair gives a negative
/// normal stress, i.e. a positive pressure.
inline SymTensor pair_force_stress(const Vec3& r, const Vec3& force_on_i) { return sym_outer(r, force_on_i); }

}  // namespace jamflow::interactions
