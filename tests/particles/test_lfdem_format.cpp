// LF_DEM text format: the shared reference file (published counts, box, minimum gap),
// axis mapping, write -> read round trip, malformed files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "configuration_checks.hpp"
#include "jamflow/particles/initial_configuration.hpp"
#include "jamflow/particles/lfdem_format.hpp"

namespace jamflow {
namespace {

const std::string kReference = std::string(JAMFLOW_REFERENCE_DIR) + "/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat";

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "jamflow_particles_" + std::to_string(::getpid()) + "_" + name;
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

/// The message of the runtime_error thrown by reading `path` ("" if none).
std::string read_error(const std::string& path) {
  try {
    read_lfdem_configuration(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(LfdemFormat, ReadsSharedReferenceConfiguration) {
  const Configuration c = read_lfdem_configuration(kReference);
  ASSERT_EQ(c.size(), 200u);
  for (std::size_t k = 0; k < 147; ++k) ASSERT_EQ(c.radius[k], 1.0) << k;
  for (std::size_t k = 147; k < 200; ++k) ASSERT_EQ(c.radius[k], 1.4) << k;
  EXPECT_EQ(c.box.lx, 13.9626);
  EXPECT_EQ(c.box.ly, 13.9626);
  EXPECT_EQ(c.box.lz, 13.9626);
  EXPECT_EQ(c.strain, 0.0);
  // Box side printed with 6 digits: phi matches 0.45 to ~1e-5.
  EXPECT_NEAR(c.volume_fraction(), 0.45, 2e-5);
  // First particle line "6.58689 10.1323 13.892 1" (x flow, y vorticity, z gradient).
  EXPECT_EQ(c.position[0].x, 6.58689);
  EXPECT_EQ(c.position[0].y, 13.892);
  EXPECT_EQ(c.position[0].z, 10.1323);
  EXPECT_TRUE(test::inside_box(c));
  // LF_DEM's published minimum reduced gap at strain 0 (data/README.md): 0.0575972; the file
  // holds 6 significant digits, so agreement to ~1e-4.
  EXPECT_NEAR(test::brute_force_min_reduced_gap(c), 0.0575972, 2e-4);
}

void expect_same(const Configuration& a, const Configuration& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.box.lx, b.box.lx);
  EXPECT_EQ(a.box.ly, b.box.ly);
  EXPECT_EQ(a.box.lz, b.box.lz);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a.radius[k], b.radius[k]) << k;
    ASSERT_EQ(a.position[k].x, b.position[k].x) << k;
    ASSERT_EQ(a.position[k].y, b.position[k].y) << k;
    ASSERT_EQ(a.position[k].z, b.position[k].z) << k;
  }
}

TEST(LfdemFormat, WriteReadRoundTripIsExact) {
  const std::string path = temp_path("roundtrip.dat");
  const Configuration ref = read_lfdem_configuration(kReference);
  write_lfdem_configuration(path, ref);
  expect_same(ref, read_lfdem_configuration(path));
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());

  InitSpec spec;
  spec.count = 300;
  spec.volume_fraction = 0.5;
  spec.box_aspect_y = 1.5;  // non-cubic: exercises the y <-> z swap of the box
  spec.box_aspect_z = 0.8;
  Configuration gen = generate_configuration(spec);
  gen.strain = 0.25;  // shift 0.25 Ly < Lx: recovered up to rounding
  // Sheared affinely, as a run would have: setting the strain alone would move the images
  // across the y boundary onto particles, which the reader refuses.
  const LeesEdwards le(gen.box, gen.strain);
  for (Vec3& p : gen.position) {
    p.x += gen.strain * p.y;
    le.wrap(p);
  }
  write_lfdem_configuration(path, gen);
  const Configuration back = read_lfdem_configuration(path);
  expect_same(gen, back);
  EXPECT_NEAR(back.strain, 0.25, 1e-15);
  std::remove(path.c_str());
}

TEST(LfdemFormat, HeaderKeysByNameAndDispx) {
  // Keys in another order, dispx instead of disp, trailing blanks, their ly != lz.
  const std::string path = temp_path("keys.dat");
  write_text(path,
             "# lx lz ly np2 np1 dispx dispy  \n"
             "# 10 8 6 1 1 2 0  \n"
             "1 2 3 1  \n"
             "5 4 7 1.4\n");
  const Configuration c = read_lfdem_configuration(path);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.box.lx, 10.0);
  EXPECT_EQ(c.box.ly, 8.0);  // our gradient edge = their lz
  EXPECT_EQ(c.box.lz, 6.0);  // our vorticity edge = their ly
  EXPECT_DOUBLE_EQ(c.strain, 2.0 / 8.0);
  EXPECT_EQ(c.position[1].x, 5.0);
  EXPECT_EQ(c.position[1].y, 7.0);
  EXPECT_EQ(c.position[1].z, 4.0);
  EXPECT_EQ(c.radius[1], 1.4);
  std::remove(path.c_str());
}

void expect_one_line_error_containing(const std::string& path, const std::string& fragment) {
  const std::string msg = read_error(path);
  ASSERT_FALSE(msg.empty()) << "no error for " << path;
  EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(LfdemFormat, MalformedFilesGiveOneLineErrors) {
  expect_one_line_error_containing(temp_path("does_not_exist.dat"), "cannot open");

  const std::string path = temp_path("bad.dat");
  const std::string header = "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 1 0.1 10 10 10 0.05 0.05 0\n";
  write_text(path, header + "1 2 3 1\n1 2 x 1\n4 5 6 1.4\n");
  expect_one_line_error_containing(path, ":4:");  // the bad particle line, numbered from 1

  write_text(path, header + "1 2 3 1\n1 2 3\n4 5 6 1.4\n");
  expect_one_line_error_containing(path, ":4:");

  write_text(path, header + "1 2 3 1\n4 5 6 1.4\n");
  expect_one_line_error_containing(path, "np1 + np2 = 3");

  write_text(path, header + "1 2 3 1\n4 5 6 1.4\n7 8 9 1\n1 1 1 1\n");
  expect_one_line_error_containing(path, "np1 + np2 = 3");

  write_text(path, "# np1 np2 vf lx ly\n# 2 1 0.1 10 10\n");
  expect_one_line_error_containing(path, "lz");

  write_text(path, "# np1 np2 lx ly lz\n# 2 1 10 10\n");
  expect_one_line_error_containing(path, ":2:");

  write_text(path, "1 2 3 1\n");
  expect_one_line_error_containing(path, ":1:");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace jamflow
