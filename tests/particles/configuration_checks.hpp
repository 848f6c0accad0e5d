#pragma once
// Independent checks of configurations for the particles tests: brute-force O(N^2)
// minimum-image gaps (no cell list), species volume fractions.
#include <algorithm>
#include <cmath>
#include <limits>

#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/particles/particle_store.hpp"

namespace jamflow::test {

inline constexpr double kPi = 3.14159265358979323846;

/// Smallest surface gap r - a_i - a_j over all pairs (periodic minimum image, no shear)
/// and over each particle and its own nearest image (L_min - 2 a_i).
inline double brute_force_min_surface_gap(const Configuration& c) {
  const LeesEdwards box(c.box, 0.0);
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < c.size(); ++i) {
    gap = std::min(gap, c.box.min_length() - 2.0 * c.radius[i]);
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      const Vec3 r = box.minimum_image(c.position[i], c.position[j]).r;
      gap = std::min(gap, norm(r) - c.radius[i] - c.radius[j]);
    }
  }
  return gap;
}

/// Smallest reduced gap h = 2r/(a_i + a_j) - 2 (docs/conventions.md), brute force.
inline double brute_force_min_reduced_gap(const Configuration& c) {
  const LeesEdwards box(c.box, c.strain);
  double h = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      const Vec3 r = box.minimum_image(c.position[i], c.position[j]).r;
      h = std::min(h, 2.0 * norm(r) / (c.radius[i] + c.radius[j]) - 2.0);
    }
  return h;
}

inline bool inside_box(const Configuration& c) {
  for (const Vec3& p : c.position) {
    if (!(p.x >= 0 && p.x < c.box.lx && p.y >= 0 && p.y < c.box.ly && p.z >= 0 && p.z < c.box.lz)) return false;
  }
  return true;
}

}  // namespace jamflow::test
