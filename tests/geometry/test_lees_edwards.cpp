// Lees-Edwards geometry: wrapping, image shift, minimum image and velocity jump, checked
// against direct constructions of the sheared periodic lattice of images.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "jamflow/geometry/lees_edwards.hpp"

using namespace jamflow;

namespace {
const Box kBox{10.0, 7.0, 5.0};

/// Image (nx, ny, nz) of x in the sheared lattice: y + ny Ly carries x + ny * strain * Ly.
Vec3 lattice_image(const Vec3& x, int nx, int ny, int nz, double strain) {
  return {x.x + nx * kBox.lx + ny * strain * kBox.ly, x.y + ny * kBox.ly, x.z + nz * kBox.lz};
}

/// Brute force: the shortest separation over all images within +-2 boxes.
Vec3 brute_minimum_image(const Vec3& xi, const Vec3& xj, double strain) {
  Vec3 best{};
  double best2 = std::numeric_limits<double>::max();
  for (int ny = -2; ny <= 2; ++ny)
    for (int nx = -6; nx <= 6; ++nx)  // the shift can be many Lx for large strain
      for (int nz = -2; nz <= 2; ++nz) {
        Vec3 r = lattice_image(xj, nx, ny, nz, strain) - xi;
        if (norm2(r) < best2) {
          best2 = norm2(r);
          best = r;
        }
      }
  return best;
}
}  // namespace

TEST(LeesEdwards, ShiftIsStrainTimesLyModuloLx) {
  for (double strain : {0.0, 0.3, 1.7, -0.4, 12.25}) {
    LeesEdwards le(kBox, strain);
    double expected = std::fmod(strain * kBox.ly, kBox.lx);
    if (expected < 0) expected += kBox.lx;
    EXPECT_NEAR(le.shift(), expected, 1e-12) << "strain " << strain;
    EXPECT_GE(le.shift(), 0.0);
    EXPECT_LT(le.shift(), kBox.lx);
  }
}

TEST(LeesEdwards, AdvanceAccumulatesStrainOfEitherSign) {
  LeesEdwards le(kBox, 0.0);
  le.advance(0.7);
  le.advance(-1.1);
  EXPECT_NEAR(le.strain(), -0.4, 1e-15);
  EXPECT_NEAR(le.shift(), kBox.lx - 0.4 * kBox.ly, 1e-12);
}

TEST(LeesEdwards, WrapCrossingTopMovesByShiftAndJumpsVelocity) {
  LeesEdwards le(kBox, 0.3);
  const double rate = 2.5;
  Vec3 x{1.0, kBox.ly + 0.5, 2.0};
  Vec3 u_total{rate * x.y, 0.0, 0.0};  // affine velocity at the unwrapped position
  int k = le.wrap(x);
  le.jump_velocity(u_total, k, rate);
  EXPECT_EQ(k, 1);
  EXPECT_NEAR(x.y, 0.5, 1e-14);
  EXPECT_NEAR(x.x, wrap_periodic(1.0 - 0.3 * kBox.ly, kBox.lx), 1e-14);
  // After the jump the total velocity is again the affine velocity at the wrapped position.
  EXPECT_NEAR(u_total.x, rate * x.y, 1e-13);
}

TEST(LeesEdwards, WrapCrossingBottomAndManyBoxes) {
  for (double strain : {0.0, 0.5, 1.7, -0.4}) {
    LeesEdwards le(kBox, strain);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-25.0, 25.0);
    for (int t = 0; t < 1000; ++t) {
      Vec3 x{u(rng), u(rng), u(rng)};
      Vec3 w = x;
      int k = le.wrap(w);
      EXPECT_GE(w.x, 0.0);
      EXPECT_LT(w.x, kBox.lx);
      EXPECT_GE(w.y, 0.0);
      EXPECT_LT(w.y, kBox.ly);
      EXPECT_GE(w.z, 0.0);
      EXPECT_LT(w.z, kBox.lz);
      // w must be a lattice image of x: x = w + k Ly (y) + k*shift + m Lx (x) + n Lz (z).
      Vec3 back = le.y_image(w, k);
      double mx = (x.x - back.x) / kBox.lx, mz = (x.z - w.z) / kBox.lz;
      EXPECT_NEAR(back.y, x.y, 1e-12);
      EXPECT_NEAR(mx, std::round(mx), 1e-10);
      EXPECT_NEAR(mz, std::round(mz), 1e-10);
    }
  }
}

TEST(LeesEdwards, MinimumImageMatchesBruteForceAtAnyStrain) {
  for (double strain : {0.0, 0.3, 0.5, 1.7, -0.4, 3.14}) {
    LeesEdwards le(kBox, strain);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> ux(0, kBox.lx), uy(0, kBox.ly), uz(0, kBox.lz);
    for (int t = 0; t < 2000; ++t) {
      Vec3 xi{ux(rng), uy(rng), uz(rng)}, xj{ux(rng), uy(rng), uz(rng)};
      Separation s = le.minimum_image(xi, xj);
      Vec3 ref = brute_minimum_image(xi, xj, strain);
      // Only pairs closer than half the smallest box edge have a unique minimum image.
      if (norm(ref) < 0.5 * kBox.min_length()) {
        EXPECT_NEAR(s.r.x, ref.x, 1e-10);
        EXPECT_NEAR(s.r.y, ref.y, 1e-10);
        EXPECT_NEAR(s.r.z, ref.z, 1e-10);
      }
      // The reported y image is the one used: r_y = y_j + k Ly - y_i.
      EXPECT_NEAR(s.r.y, xj.y + s.y_image * kBox.ly - xi.y, 1e-12);
    }
  }
}

TEST(LeesEdwards, RelativeAffineVelocityIncludesJumpAcrossShearPlane) {
  // Particle i near the top, j near the bottom: j's image above moves faster by rate*Ly.
  LeesEdwards le(kBox, 0.2);
  const double rate = -1.3;  // negative rates too
  Vec3 xi{3.0, kBox.ly - 0.2, 1.0}, xj{3.0 + 0.2 * kBox.ly, 0.3, 1.0};
  xj.x = wrap_periodic(xj.x, kBox.lx);
  Separation s = le.minimum_image(xi, xj);
  ASSERT_EQ(s.y_image, 1);
  Vec3 image_j = le.y_image(xj, s.y_image);
  Vec3 u_image_j = LeesEdwards::affine_velocity(image_j, rate);  // velocity of the image
  Vec3 u_i = LeesEdwards::affine_velocity(xi, rate);
  Vec3 rel = LeesEdwards::affine_relative_velocity(s.r, rate);
  EXPECT_NEAR(rel.x, (u_image_j - u_i).x, 1e-12);
  // and the image velocity equals j's own velocity plus the jump rate*Ly
  EXPECT_NEAR(u_image_j.x, LeesEdwards::affine_velocity(xj, rate).x + rate * kBox.ly, 1e-12);
}
