#pragma once
// Independent checks of configurations for the particles tests: brute-force O(N^2)
// minimum-image gaps (no cell list), species volume fractions.
#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/particles/initial_configuration.hpp"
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

inline double cube(double a) { return a * a * a; }

/// Checks every generated configuration must pass.
inline void expect_valid(const InitSpec& spec, const Configuration& c) {
  ASSERT_EQ(c.size(), spec.count);
  ASSERT_EQ(c.position.size(), spec.count);
  EXPECT_EQ(c.strain, 0.0);
  // Cubic box by default, volume fraction exact from the box.
  EXPECT_DOUBLE_EQ(c.box.ly, c.box.lx * spec.box_aspect_y);
  EXPECT_DOUBLE_EQ(c.box.lz, c.box.lx * spec.box_aspect_z);
  EXPECT_NEAR(c.volume_fraction() / spec.volume_fraction, 1.0, 1e-12);
  EXPECT_TRUE(inside_box(c));

  // Species: N1 = round(phi1 V / v1), V = N / (phi1/v1 + phi2/v2), small ones first.
  const double v1 = (4.0 / 3.0 * kPi) * cube(1.0), v2 = (4.0 / 3.0 * kPi) * cube(spec.size_ratio);
  const double phi1 = spec.volume_fraction * spec.small_volume_share, phi2 = spec.volume_fraction - phi1;
  const auto small = static_cast<std::size_t>(std::round(phi1 * spec.count / (phi1 / v1 + phi2 / v2) / v1));
  for (std::size_t k = 0; k < c.size(); ++k) ASSERT_EQ(c.radius[k], k < small ? 1.0 : spec.size_ratio) << k;
  const SpeciesCounts counts = bidisperse_counts(spec);
  EXPECT_EQ(counts.small, small);
  EXPECT_EQ(counts.large, spec.count - small);
  // Species volume fractions match the requested share within one particle's rounding.
  const double V = c.box.volume();
  EXPECT_NEAR(small * v1 / V, phi1, (v1 + v2) / V);
  EXPECT_NEAR((c.size() - small) * v2 / V, phi2, (v1 + v2) / V);

  EXPECT_GE(brute_force_min_surface_gap(c), kMinimumSurfaceGap);
}

}  // namespace jamflow::test
