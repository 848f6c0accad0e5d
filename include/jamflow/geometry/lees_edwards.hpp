#pragma once
// The sheared periodic box (Lees-Edwards). The ONLY place in jamflow that knows about
// periodic images, the image shift and the velocity jump; every other module asks it.
//
// Conventions (docs/conventions.md): x = flow, y = gradient, z = vorticity.
// Imposed flow U_inf(r) = rate * y * e_x, with y in [0, Ly) (zero velocity at the bottom
// plane), vorticity Omega_inf = -rate/2 e_z, rate-of-strain E_inf = rate/2 (e_x e_y + e_y e_x).
// The image of the box above (y + Ly) is displaced by +shift in x, shift = strain * Ly
// wrapped into [0, Lx), and moves faster by rate * Ly in x.
#include <cstdint>

#include "jamflow/geometry/vec3.hpp"

namespace jamflow {

/// Edge lengths of the periodic box, in units of the small radius a.
struct Box {
  double lx = 0.0, ly = 0.0, lz = 0.0;
  double volume() const { return lx * ly * lz; }
  double length(int axis) const { return axis == 0 ? lx : (axis == 1 ? ly : lz); }
  /// Smallest edge: a pair range above half of it makes the minimum image ambiguous.
  double min_length() const;
};

/// Minimum-image separation of a pair: r = x_j(image) - x_i, and the number of times the
/// image of j is displaced by +Ly (crossings, -1, 0 or +1 for a minimum image).
struct Separation {
  Vec3 r;
  int y_image = 0;
};

class LeesEdwards {
 public:
  /// Box with cumulative strain `strain` (image shift = strain * Ly mod Lx).
  explicit LeesEdwards(Box box, double strain = 0.0);

  const Box& box() const { return box_; }
  double strain() const { return strain_; }
  /// Image shift in [0, Lx): x displacement of the image above (y + Ly).
  double shift() const { return shift_; }

  /// Advance the cumulative strain by d_strain (any sign); the shift follows.
  void advance(double d_strain);
  /// Set the cumulative strain directly (restart); the shift follows.
  void set_strain(double strain);

  /// Wrap a position into [0,Lx) x [0,Ly) x [0,Lz). Returns k, the number of times the
  /// position was moved down by one box in y (k = +1: it crossed y = Ly upwards and moved
  /// by -Ly in y and -shift in x). Total velocities must then be updated with
  /// `jump_velocity(u, k, rate)`; non-affine velocities are unaffected.
  int wrap(Vec3& position) const;

  /// Velocity jump of a particle wrapped k times (see wrap): u_x -= k * rate * Ly.
  void jump_velocity(Vec3& total_velocity, int k, double rate) const;

  /// Minimum-image separation r = x_j - x_i over all sheared images of j.
  /// Requires both positions inside the box (as wrap leaves them).
  Separation minimum_image(const Vec3& xi, const Vec3& xj) const;

  /// Image of position x displaced by k boxes in y (x + k*shift, y + k*Ly).
  Vec3 y_image(const Vec3& x, int k) const;

  /// Affine (imposed) velocity at position x for shear rate `rate`: rate * y e_x.
  static Vec3 affine_velocity(const Vec3& x, double rate) { return {rate * x.y, 0.0, 0.0}; }
  /// Affine angular velocity: half the vorticity, -rate/2 e_z.
  static Vec3 affine_angular_velocity(double rate) { return {0.0, 0.0, -0.5 * rate}; }

  /// Relative affine velocity of a pair separated by r: U_inf(x_i + r) - U_inf(x_i) =
  /// rate * r_y e_x. This holds across the shear plane too, because an image displaced by
  /// one box in y moves faster by rate * Ly: the velocity jump is built in.
  static Vec3 affine_relative_velocity(const Vec3& r, double rate) { return {rate * r.y, 0.0, 0.0}; }

 private:
  Box box_;
  double strain_ = 0.0;
  double shift_ = 0.0;
};

/// x modulo L into [0, L), robust for any magnitude and sign.
double wrap_periodic(double x, double L);

}  // namespace jamflow
