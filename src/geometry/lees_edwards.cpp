#include "jamflow/geometry/lees_edwards.hpp"

#include <algorithm>
#include <cmath>

namespace jamflow {

double Box::min_length() const { return std::min({lx, ly, lz}); }

double wrap_periodic(double x, double L) {
  double w = x - L * std::floor(x / L);
  // floor can leave w == L for tiny negative x (rounding); fold it back.
  return w >= L ? w - L : w;
}

LeesEdwards::LeesEdwards(Box box, double strain) : box_(box) { set_strain(strain); }

void LeesEdwards::set_strain(double strain) {
  strain_ = strain;
  shift_ = wrap_periodic(strain_ * box_.ly, box_.lx);
}

void LeesEdwards::advance(double d_strain) { set_strain(strain_ + d_strain); }

int LeesEdwards::wrap(Vec3& p) const {
  const int k = static_cast<int>(std::floor(p.y / box_.ly));
  if (k != 0) {
    p.y -= k * box_.ly;
    p.x -= k * shift_;
  }
  p.x = wrap_periodic(p.x, box_.lx);
  p.y = wrap_periodic(p.y, box_.ly);
  p.z = wrap_periodic(p.z, box_.lz);
  return k;
}

void LeesEdwards::jump_velocity(Vec3& u, int k, double rate) const { u.x -= k * rate * box_.ly; }

Vec3 LeesEdwards::y_image(const Vec3& x, int k) const { return {x.x + k * shift_, x.y + k * box_.ly, x.z}; }

Separation LeesEdwards::minimum_image(const Vec3& xi, const Vec3& xj) const {
  Separation s;
  s.r = xj - xi;
  // Gradient direction first: choosing the y image fixes the x offset of that image.
  if (s.r.y > 0.5 * box_.ly) {
    s.r.y -= box_.ly;
    s.r.x -= shift_;
    s.y_image = -1;
  } else if (s.r.y < -0.5 * box_.ly) {
    s.r.y += box_.ly;
    s.r.x += shift_;
    s.y_image = +1;
  }
  s.r.x -= box_.lx * std::round(s.r.x / box_.lx);
  s.r.z -= box_.lz * std::round(s.r.z / box_.lz);
  return s;
}

}  // namespace jamflow
