// generate_configuration: overlap-free (brute force), exact volume fraction, species mix
// per method doc section 8, determinism, argument checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <tuple>

#include "configuration_checks.hpp"
#include "jamflow/particles/initial_configuration.hpp"

namespace jamflow {
namespace {

using test::expect_valid;

class GenerateGrid : public ::testing::TestWithParam<std::tuple<std::size_t, double>> {};

TEST_P(GenerateGrid, OverlapFreeWithRequestedVolumeFractionAndMix) {
  InitSpec spec;
  spec.count = std::get<0>(GetParam());
  spec.volume_fraction = std::get<1>(GetParam());
  spec.seed = 7;
  const Configuration c = generate_configuration(spec);
  expect_valid(spec, c);
}

INSTANTIATE_TEST_SUITE_P(Particles, GenerateGrid,
                         ::testing::Combine(::testing::Values(std::size_t{2}, std::size_t{100}, std::size_t{500},
                                                              std::size_t{2000}),
                                            ::testing::Values(0.3, 0.56, 0.60)));

TEST(GenerateConfiguration, NearRandomClosePackingN200) {
  InitSpec spec;
  spec.count = 200;
  spec.volume_fraction = 0.64;
  const Configuration c = generate_configuration(spec);
  expect_valid(spec, c);
}

TEST(GenerateConfiguration, LfdemCheckCaseCountsAndBox) {
  // Published LF_DEM check configuration (data/README.md): N = 200, phi = 0.45 -> 147 small
  // + 53 large, cubic box of side 13.9626.
  InitSpec spec;
  spec.count = 200;
  spec.volume_fraction = 0.45;
  const SpeciesCounts n = bidisperse_counts(spec);
  EXPECT_EQ(n.small, 147u);
  EXPECT_EQ(n.large, 53u);
  const Configuration c = generate_configuration(spec);
  EXPECT_NEAR(c.box.lx, 13.9626, 5e-5);
  expect_valid(spec, c);
}

TEST(GenerateConfiguration, MonodisperseAndAnisotropicBox) {
  InitSpec spec;
  spec.count = 300;
  spec.volume_fraction = 0.5;
  spec.size_ratio = 1.0;
  spec.box_aspect_y = 0.5;
  spec.box_aspect_z = 2.0;
  const Configuration c = generate_configuration(spec);
  expect_valid(spec, c);
}

TEST(GenerateConfiguration, SameSeedIsBitwiseIdenticalOtherSeedDiffers) {
  InitSpec spec;
  spec.count = 500;
  spec.volume_fraction = 0.56;
  spec.seed = 12345;
  const Configuration a = generate_configuration(spec), b = generate_configuration(spec);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), a.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.radius.data(), b.radius.data(), a.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.box, &b.box, sizeof(Box)), 0);
  spec.seed = 12346;
  const Configuration d = generate_configuration(spec);
  std::size_t same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += (a.position[k].x == d.position[k].x) ? 1 : 0;
  EXPECT_LT(same, a.size() / 10);
}

TEST(GenerateConfiguration, RejectsBadSpecs) {
  InitSpec ok;
  ok.count = 100;
  ok.volume_fraction = 0.5;
  auto expect_invalid = [](InitSpec s) { EXPECT_THROW(generate_configuration(s), std::invalid_argument); };
  InitSpec s = ok;
  s.volume_fraction = 0.65;
  expect_invalid(s);
  s = ok;
  s.volume_fraction = 0.0;
  expect_invalid(s);
  s = ok;
  s.volume_fraction = std::nan("");
  expect_invalid(s);
  s = ok;
  s.count = 1;
  expect_invalid(s);
  s = ok;
  s.size_ratio = 0.9;
  expect_invalid(s);
  s = ok;
  s.small_volume_share = 1.5;
  expect_invalid(s);
  s = ok;
  s.box_aspect_y = 0.0;
  expect_invalid(s);
  // Two spheres in a box smaller than a large diameter: a particle would touch its image.
  s = ok;
  s.count = 2;
  s.box_aspect_z = 0.1;
  expect_invalid(s);
  try {
    s = ok;
    s.volume_fraction = 0.7;
    generate_configuration(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("volume_fraction"), std::string::npos);
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace jamflow
