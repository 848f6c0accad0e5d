// Slow generate_configuration cases (label long): larger N and phi = 0.64 at N = 2000.
#include <gtest/gtest.h>

#include "configuration_checks.hpp"
#include "jamflow/particles/initial_configuration.hpp"

namespace jamflow {
namespace {

void generate_and_check(std::size_t n, double phi, std::uint64_t seed) {
  InitSpec spec;
  spec.count = n;
  spec.volume_fraction = phi;
  spec.seed = seed;
  test::expect_valid(spec, generate_configuration(spec));
}

TEST(GenerateConfigurationLong, N2000AtRandomClosePacking) { generate_and_check(2000, 0.64, 3); }
TEST(GenerateConfigurationLong, N10000At056) { generate_and_check(10000, 0.56, 4); }
TEST(GenerateConfigurationLong, N10000At060) { generate_and_check(10000, 0.60, 5); }

}  // namespace
}  // namespace jamflow
