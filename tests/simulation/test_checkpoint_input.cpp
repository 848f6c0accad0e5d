// Damaged checkpoints are bad input: read_checkpoint throws jamflow::InputError, one line
// naming the file and the dataset or attribute at fault, for files that HDF5 reads without
// complaint but whose content is inconsistent or impossible. The files are written here
// with the checkpoint layout of write_checkpoint, undamaged first (it must read back).
#include <gtest/gtest.h>
#include <mpi.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "jamflow/input_error.hpp"
#include "jamflow/io/h5_file.hpp"
#include "jamflow/simulation/checkpoint.hpp"

namespace jamflow::simulation {
namespace {

/// What the fake checkpoint holds; a test damages one field.
struct Content {
  std::vector<double> position, radius;
  std::vector<std::int64_t> contact_gids = {0, 1};
  std::vector<double> xi = {0.0, 0.01, 0.0};
  std::vector<std::int32_t> state = {2};
  std::vector<std::int64_t> owners = {0, 0, 0, 0};
  double kn = 1e4, time = 1.5, lx = 10.0;
  std::string format = "jamflow-checkpoint-1";
  bool with_time = true;
};

/// Eight unit spheres on a cubic lattice of spacing 5 in a box of 10: far apart.
Content lattice() {
  Content c;
  for (int k = 0; k < 8; ++k) {
    c.position.insert(c.position.end(), {1.0 + 5.0 * (k & 1), 1.0 + 5.0 * ((k >> 1) & 1), 1.0 + 5.0 * (k >> 2)});
    c.radius.push_back(1.0);
  }
  return c;
}

void write(const std::string& path, const Content& c) {
  io::H5Writer w(MPI_COMM_SELF, path);
  std::vector<std::int64_t> gids(c.position.size() / 3), rgids(c.radius.size());
  for (std::size_t k = 0; k < gids.size(); ++k) gids[k] = static_cast<std::int64_t>(k);
  for (std::size_t k = 0; k < rgids.size(); ++k) rgids[k] = static_cast<std::int64_t>(k);
  w.write_rows_by_gid("/particles/position", gids, c.position.data(), 3);
  w.write_rows_by_gid("/particles/radius", rgids, c.radius.data(), 1);
  w.write_concat("/contacts/gids", c.contact_gids.data(), c.contact_gids.size() / 2, 2);
  w.write_concat("/contacts/xi_t", c.xi.data(), c.xi.size() / 3, 3);
  w.write_concat("/contacts/state", c.state.data(), c.state.size(), 1);
  w.write_concat("/decomposition/owners", c.owners.data(), c.owners.size(), 1);
  const std::vector<double> flow = {0, 0, 0, 0, 0, 0};
  w.write_concat("/flow_state", flow.data(), flow.size(), 1);
  w.attribute("lx", c.lx);
  w.attribute("ly", 10.0);
  w.attribute("lz", 10.0);
  for (const char* name : {"strain", "strain_start", "next_output", "next_snapshot", "next_checkpoint",
                           "interval_max_overlap", "interval_dt_sum", "dt_error_cap"})
    w.attribute(name, 0.0);
  if (c.with_time) w.attribute("time", c.time);
  w.attribute("kn", c.kn);
  for (const char* name : {"step", "snapshot_index", "interval_steps", "interval_cg"})
    w.attribute(name, std::int64_t{0});
  w.attribute("ranks", std::int64_t{1});
  w.attribute("format", c.format);
  w.close();
}

std::string temp_path() { return ::testing::TempDir() + "jamflow_checkpoint_" + std::to_string(::getpid()) + ".h5"; }

/// The InputError message of reading `c` back ("accepted" if it reads).
std::string error_of(const Content& c) {
  const std::string path = temp_path();
  write(path, c);
  std::string message = "accepted";
  try {
    read_checkpoint(MPI_COMM_SELF, path);
  } catch (const InputError& e) {
    message = e.what();
  }
  std::remove(path.c_str());
  return message;
}

void expect_refused(const std::function<void(Content&)>& damage, const std::string& fragment) {
  Content c = lattice();
  damage(c);
  const std::string message = error_of(c);
  EXPECT_NE(message.find("checkpoint '" + temp_path() + "'"), std::string::npos) << message;
  EXPECT_NE(message.find(fragment), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(CheckpointInput, AnUndamagedFileReadsBack) {
  const std::string path = temp_path();
  write(path, lattice());
  const Checkpoint c = read_checkpoint(MPI_COMM_SELF, path);
  EXPECT_EQ(c.configuration.size(), 8u);
  EXPECT_EQ(c.contacts.size(), 1u);
  EXPECT_EQ(c.time, 1.5);
  std::remove(path.c_str());
}

TEST(CheckpointInput, InconsistentDatasetsNameThemselves) {
  expect_refused([](Content& c) { c.position.resize(21); }, "/particles/position holds 21 values, expected 3 x 8");
  expect_refused(
      [](Content& c) {
        c.xi.push_back(0.0);
        c.xi.push_back(0.0);
        c.xi.push_back(0.0);
      },
      "/contacts/gids, /contacts/xi_t, /contacts/state disagree");
  expect_refused([](Content& c) { c.contact_gids = {3, 9}; }, "/contacts/gids row 0: pair (3, 9)");
  expect_refused([](Content& c) { c.contact_gids = {4, 4}; }, "/contacts/gids row 0");
  expect_refused([](Content& c) { c.state = {7}; }, "/contacts/state row 0: state 7");
  expect_refused([](Content& c) { c.owners[2] = 5; }, "/decomposition/owners row 2: rank 5");
}

TEST(CheckpointInput, ImpossibleValuesNameThemselves) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_refused([&](Content& c) { c.position[4] = nan; }, "particle 1 (/particles row 1): coordinate nan");
  expect_refused([](Content& c) { c.radius[3] = -1.0; }, "particle 3 (/particles row 3): radius -1");
  expect_refused([](Content& c) { c.position[3] = c.position[0] + 0.5; }, "lie on top of each other");
  expect_refused([](Content& c) { c.lx = 0.0; }, "box edge x");
  expect_refused([&](Content& c) { c.kn = nan; }, "attribute kn");
  expect_refused([&](Content& c) { c.time = std::numeric_limits<double>::infinity(); }, "attribute time");
  expect_refused([](Content& c) { c.format = "something-else"; }, "attribute format = 'something-else'");
}

TEST(CheckpointInput, MissingAttributeIsBadInputNamingIt) {
  Content c = lattice();
  c.with_time = false;
  const std::string message = error_of(c);
  EXPECT_NE(message.find("missing attribute /:time"), std::string::npos) << message;
}

}  // namespace
}  // namespace jamflow::simulation
