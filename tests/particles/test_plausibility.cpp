// Physical plausibility of configurations read from files (plausibility.hpp): each refusal
// reason on a small hand-made configuration, and the search for particles on top of each
// other against a brute-force search over all pairs, through the sheared periodic images.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "jamflow/input_error.hpp"
#include "jamflow/particles/initial_configuration.hpp"
#include "jamflow/particles/lfdem_format.hpp"
#include "jamflow/particles/plausibility.hpp"

namespace jamflow {
namespace {

std::string name(std::size_t k) { return "particle " + std::to_string(k); }

/// Four unit spheres well apart in a 10 x 10 x 10 box.
Configuration sparse() {
  Configuration c;
  c.box = {10, 10, 10};
  c.position = {{1, 1, 1}, {5, 5, 5}, {8, 2, 6}, {3, 8, 3}};
  c.radius = {1, 1, 1.4, 1};
  return c;
}

TEST(Plausibility, AcceptsAPlausibleConfiguration) {
  EXPECT_EQ(implausibility(sparse(), name), "");
  InitSpec spec;
  spec.count = 200;
  spec.volume_fraction = 0.6;
  EXPECT_EQ(implausibility(generate_configuration(spec), name), "");
}

TEST(Plausibility, NamesEachImpossibleFeature) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto with = [](auto change) {
    Configuration c = sparse();
    change(c);
    return implausibility(c, name);
  };
  EXPECT_EQ(implausibility(Configuration{}, name), "no particles");
  EXPECT_NE(with([](Configuration& c) { c.box.ly = 0; }).find("box edge y"), std::string::npos);
  EXPECT_NE(with([&](Configuration& c) { c.box.lz = nan; }).find("box edge z"), std::string::npos);
  EXPECT_NE(with([](Configuration& c) { c.radius[2] = -1; }).find("particle 2: radius"), std::string::npos);
  EXPECT_NE(with([&](Configuration& c) { c.position[1].y = nan; }).find("particle 1: coordinate"), std::string::npos);
  EXPECT_NE(with([](Configuration& c) { c.position[3].x = 1e308; }).find("box lengths away"), std::string::npos);
  EXPECT_NE(with([](Configuration& c) { c.box = {2, 2, 2}; }).find("cannot hold"), std::string::npos);
  EXPECT_NE(with([](Configuration& c) { c.box = {1e3, 1e3, 1e3}; }).find("far too large"), std::string::npos);
  EXPECT_EQ(with([](Configuration& c) {
              c.position[1] = {1.5, 1, 1};
            }),
            "particle 0 and particle 1 lie on top of each other (the centre of one is inside the other)");
}

/// Brute force: the later particle of the first pair on top of each other (every pair,
/// minimum image through the sheared periodic box), or c.size() if none.
std::size_t first_on_top(const Configuration& c) {
  const LeesEdwards le(c.box, c.strain);
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j)
      if (norm(le.minimum_image(c.position[i], c.position[j]).r) < std::max(c.radius[i], c.radius[j])) return j;
  return c.size();
}
bool any_pair_on_top(const Configuration& c) { return first_on_top(c) < c.size(); }

/// A configuration generated at strain 0 and then sheared: its images across the y boundary
/// move by the shift and may land on particles; those particles are dropped.
Configuration sheared(Configuration c, double strain) {
  c.strain = strain;
  for (std::size_t k = first_on_top(c); k < c.size(); k = first_on_top(c)) {
    c.position.erase(c.position.begin() + static_cast<std::ptrdiff_t>(k));
    c.radius.erase(c.radius.begin() + static_cast<std::ptrdiff_t>(k));
  }
  return c;
}

TEST(Plausibility, OnTopSearchAgreesWithBruteForceAcrossShearedImages) {
  // A random configuration (no pair on top) in a sheared box; then one particle is put just
  // across the y boundary from the topmost (or bottommost) one: wrapped into the box it sits
  // at the other side, displaced by the Lees-Edwards shift, and only the images meet.
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    InitSpec spec;
    spec.count = 150;
    spec.volume_fraction = 0.4;
    spec.seed = trial + 1;
    spec.box_aspect_y = trial % 4 < 2 ? 1.0 : 1.7;
    Configuration c = sheared(generate_configuration(spec), std::uniform_real_distribution<double>(-3, 3)(rng));
    const LeesEdwards le(c.box, c.strain);
    EXPECT_EQ(implausibility(c, name), "") << trial;
    const bool top = trial % 2 == 0;
    std::size_t i = 0;
    for (std::size_t k = 1; k < c.size(); ++k)
      if (top ? c.position[k].y > c.position[i].y : c.position[k].y < c.position[i].y) i = k;
    const std::size_t j = (i + 1) % c.size();
    Vec3 p{c.position[i].x + 0.1, top ? c.box.ly + 0.05 : -0.05, c.position[i].z};
    ASSERT_LT(norm(p - c.position[i]), 1.0) << "the extreme particle is too far from the boundary";
    le.wrap(p);
    c.position[j] = p;
    ASSERT_TRUE(any_pair_on_top(c));
    EXPECT_NE(implausibility(c, name).find("on top of each other"), std::string::npos) << trial;
  }
}

TEST(Plausibility, LfdemReaderRefusesImpossibleFilesByLine) {
  auto error = [](const std::string& text) {
    std::istringstream in(text);
    try {
      read_lfdem_configuration(in, "x.dat");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string header = "# np1 np2 lx ly lz\n# 2 0 10 10 10\n";
  EXPECT_EQ(error(header + "1 1 1 1\n5 5 5 1\n"), "accepted");
  EXPECT_EQ(error(header + "1 1 1 1\n1.5 1 1 1\n"),
            "LF_DEM configuration x.dat: particle on line 3 and particle on line 4 lie on top of each other (the "
            "centre of one is inside the other)");
  EXPECT_EQ(error(header + "1 1 1 1\n5 5 5 -1\n"), "LF_DEM configuration x.dat:4: radius must be > 0");
  EXPECT_EQ(error(header + "1 nan 1 1\n5 5 5 1\n"), "LF_DEM configuration x.dat:3: 'nan' is not a number");
  EXPECT_NE(error("# np1 np2 lx ly lz\n# 2 0 2 2 2\n1 1 1 1\n1 1 1.5 1\n").find("cannot hold"), std::string::npos);
  EXPECT_NE(error("# np1 np2 vf lx ly lz\n# 2 0 0.5 10 10 10\n1 1 1 1\n5 5 5 1\n").find("header vf = 0.500000"),
            std::string::npos);
  EXPECT_EQ(error(header + "1 1 1 1\n5 5 5 1\n8 8 8 1\n"),
            "LF_DEM configuration x.dat:5: more particle lines than the header's np1 + np2 = 2");
}

}  // namespace
}  // namespace jamflow
