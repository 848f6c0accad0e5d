// Tests of module io: atomic text files, the parallel HDF5 layer and snapshots.
// Cross-rank-count check: the file is written by at most 2 ranks (a sub-communicator) and
// read on the whole world (np 1, 2, 3 registrations) and on each rank alone; the data are
// known functions of the global id, so the reads are compared bitwise with them.
#include <gtest/gtest.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "jamflow/input_error.hpp"
#include "jamflow/io/atomic_file.hpp"
#include "jamflow/io/h5_file.hpp"
#include "jamflow/io/snapshot.hpp"

#include "support/mpi_world.hpp"

namespace fs = std::filesystem;
using namespace jamflow;
using namespace jamflow::io;
using jamflow::testing_support::world_rank;
using jamflow::testing_support::world_size;

namespace {

constexpr GlobalId kN = 37;  // not a multiple of 2 or 3: uneven blocks on every rank count

/// A directory shared by all ranks of this run, removed when the test ends.
class SharedTempDir {
 public:
  SharedTempDir() {
    long id = static_cast<long>(::getpid());
    MPI_Bcast(&id, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = (fs::temp_directory_path() / ("jamflow_io_" + std::to_string(id) + "_" + info->name())).string();
    if (world_rank() == 0) ensure_directory(path_);
    MPI_Barrier(MPI_COMM_WORLD);
  }
  ~SharedTempDir() {
    MPI_Barrier(MPI_COMM_WORLD);
    if (world_rank() == 0) fs::remove_all(path_);
  }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Known functions of the global id (the "truth" every read is compared with).
double radius_of(GlobalId g) { return 1.0 + 0.4 * std::sqrt(static_cast<double>(g)) / 7.0; }
Vec3 position_of(GlobalId g) { return {std::sin(g * 1.1), 2.0 * std::cos(g * 0.7), g / 3.0}; }
Vec3 velocity_of(GlobalId g) { return {0.1 * g, -0.2 * g, 1.0 / (g + 1.0)}; }
Vec3 omega_of(GlobalId g) { return {std::exp(-0.3 * g), std::log(g + 2.0), -1e-300 * g}; }

// Pairs (j, j+1) for j < N-1 and (0, N-1); pair k has known data.
constexpr GlobalId kM = kN;
std::array<GlobalId, 2> pair_gids(GlobalId k) {
  return k < kN - 1 ? std::array<GlobalId, 2>{k, k + 1} : std::array<GlobalId, 2>{0, kN - 1};
}
Vec3 pair_force(GlobalId k) { return {k * 0.5, -std::sqrt(k + 0.5), 1.0 / 3.0}; }
double pair_normal_force(GlobalId k) { return 0.25 * k + 1.0 / 7.0; }
Vec3 pair_separation(GlobalId k) { return {0.01 * k, 1.0 / (k + 3.0), -0.5}; }
std::int32_t pair_kind(GlobalId k) { return static_cast<std::int32_t>(k % 3); }

SnapshotFrame known_frame() {
  SnapshotFrame f;
  f.strain = 0.123456789012345;
  f.shift = 1.0 / 3.0;
  f.time = 17.25;
  f.shear_rate = 1e-3 / 7.0;
  f.box = {11.5, 12.25, 13.0};
  f.step = 987654321012LL;
  return f;
}

/// Rank r of a p-rank writer owns gids g with g % p == r, stored in reverse order.
ParticleStore owned_particles(int rank, int size) {
  ParticleStore s;
  for (GlobalId g = kN - 1; g >= 0; --g)
    if (g % size == rank) s.push_back(g, radius_of(g), position_of(g), velocity_of(g), omega_of(g));
  s.n_owned = s.size();
  s.push_back(1000, 9.0, {}, {}, {});  // a ghost: must not be written
  return s;
}

/// Pair k lives on rank (k * 7) % p, so pairs are shuffled across ranks.
PairRecords owned_pairs(int rank, int size) {
  PairRecords q;
  q.kind_names = {"contact", "repulsion", "attraction"};
  for (GlobalId k = 0; k < kM; ++k) {
    if ((k * 7) % size != rank) continue;
    auto g = pair_gids(k);
    q.push_back(g[0], g[1], pair_kind(k), pair_force(k), pair_normal_force(k), pair_separation(k));
  }
  return q;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void write_known_snapshot(MPI_Comm comm, const std::string& path, bool with_pairs) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const ParticleStore store = owned_particles(rank, size);
  const PairRecords pairs = owned_pairs(rank, size);
  SnapshotData data;
  data.frame = known_frame();
  data.particles = ParticleView::owned(store);
  data.pairs = with_pairs ? &pairs : nullptr;
  write_snapshot(comm, path, data);
}

/// Writes with min(2, world size) ranks; the other ranks wait.
void write_known_snapshot_on_two_ranks(const std::string& path, bool with_pairs) {
  MPI_Comm writers = MPI_COMM_NULL;
  MPI_Comm_split(MPI_COMM_WORLD, world_rank() < 2 ? 0 : MPI_UNDEFINED, world_rank(), &writers);
  if (writers != MPI_COMM_NULL) {
    write_known_snapshot(writers, path, with_pairs);
    MPI_Comm_free(&writers);
  }
  MPI_Barrier(MPI_COMM_WORLD);
}

void expect_known_snapshot(const SnapshotFile& s, bool with_pairs) {
  const SnapshotFrame f = known_frame();
  EXPECT_TRUE(same_bits(s.frame.strain, f.strain));
  EXPECT_TRUE(same_bits(s.frame.shift, f.shift));
  EXPECT_TRUE(same_bits(s.frame.time, f.time));
  EXPECT_TRUE(same_bits(s.frame.shear_rate, f.shear_rate));
  EXPECT_TRUE(same_bits(s.frame.box.lx, f.box.lx));
  EXPECT_TRUE(same_bits(s.frame.box.ly, f.box.ly));
  EXPECT_TRUE(same_bits(s.frame.box.lz, f.box.lz));
  EXPECT_EQ(s.frame.step, f.step);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(kN));
  for (GlobalId g = 0; g < kN; ++g) {  // row == gid
    EXPECT_EQ(s.gid[g], g);
    EXPECT_TRUE(same_bits(s.radius[g], radius_of(g))) << "gid " << g;
    EXPECT_TRUE(same_bits(s.position[g], position_of(g))) << "gid " << g;
    EXPECT_TRUE(same_bits(s.velocity[g], velocity_of(g))) << "gid " << g;
    EXPECT_TRUE(same_bits(s.omega[g], omega_of(g))) << "gid " << g;
  }
  EXPECT_EQ(s.has_pairs, with_pairs);
  if (!with_pairs) return;
  ASSERT_EQ(s.pairs.size(), static_cast<std::size_t>(kM));
  EXPECT_EQ(s.pairs.kind_names, (std::vector<std::string>{"contact", "repulsion", "attraction"}));
  std::vector<bool> seen(kM, false);
  for (std::size_t i = 0; i < s.pairs.size(); ++i) {
    // Identify pair k from its gids (the row order depends on the writer's rank count).
    const auto g = s.pairs.gids[i];
    const GlobalId k = (g[0] == 0 && g[1] == kN - 1) ? kN - 1 : g[0];
    ASSERT_EQ(pair_gids(k), g);
    EXPECT_FALSE(seen[k]);
    seen[k] = true;
    EXPECT_EQ(s.pairs.kind[i], pair_kind(k));
    EXPECT_TRUE(same_bits(s.pairs.force[i], pair_force(k)));
    EXPECT_TRUE(same_bits(s.pairs.normal_force[i], pair_normal_force(k)));
    EXPECT_TRUE(same_bits(s.pairs.separation[i], pair_separation(k)));
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

}  // namespace

// ----------------------------------------------------------------------------- snapshots

TEST(Snapshot, WrittenOnTwoRanksReadsBackBitwiseOnAnyRankCount) {
  SharedTempDir dir;
  const std::string path = dir.file("snap.h5");
  write_known_snapshot_on_two_ranks(path, true);
  expect_known_snapshot(read_snapshot(MPI_COMM_WORLD, path), true);  // np 1, 2 or 3
  expect_known_snapshot(read_snapshot(MPI_COMM_SELF, path), true);   // np 1 (each rank alone)
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(Snapshot, WrittenOnAllRanksWithoutPairs) {
  SharedTempDir dir;
  const std::string path = dir.file("all.h5");
  write_known_snapshot(MPI_COMM_WORLD, path, false);
  expect_known_snapshot(read_snapshot(MPI_COMM_WORLD, path), false);
  EXPECT_EQ(read_text(xdmf_path(path)).find("Polyline"), std::string::npos);
}

TEST(Snapshot, PairEndpointsFollowTheSeparation) {
  SharedTempDir dir;
  const std::string path = dir.file("pairs.h5");
  write_known_snapshot_on_two_ranks(path, true);
  H5Reader r(MPI_COMM_WORLD, path);
  const auto gids = r.read_int64("pairs/gids");
  const auto ends = r.read_double("pairs/endpoints");
  const auto conn = r.read_int64("pairs/connectivity");
  ASSERT_EQ(ends.size(), static_cast<std::size_t>(6 * kM));
  ASSERT_EQ(conn.size(), static_cast<std::size_t>(2 * kM));
  for (GlobalId i = 0; i < kM; ++i) {
    const GlobalId lower = gids[2 * i];
    const GlobalId k = (lower == 0 && gids[2 * i + 1] == kN - 1) ? kN - 1 : lower;
    const Vec3 a{ends[6 * i], ends[6 * i + 1], ends[6 * i + 2]};
    const Vec3 b{ends[6 * i + 3], ends[6 * i + 4], ends[6 * i + 5]};
    EXPECT_TRUE(same_bits(a, position_of(lower)));
    EXPECT_TRUE(same_bits(b, position_of(lower) + pair_separation(k)));
    EXPECT_EQ(conn[2 * i], 2 * i);
    EXPECT_EQ(conn[2 * i + 1], 2 * i + 1);
  }
  EXPECT_EQ(r.attribute_int64("n_pairs"), kM);
  EXPECT_EQ(r.attribute_int64("n_particles"), kN);
  EXPECT_EQ(r.attribute_string("format"), "jamflow-snapshot");
}

TEST(Snapshot, SubsetByGidAndByPredicate) {
  SharedTempDir dir;
  const std::string path = dir.file("subset.h5");
  write_known_snapshot_on_two_ranks(path, true);
  const SnapshotFile s = read_snapshot(MPI_COMM_WORLD, path, {3, 1, 2});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.gid, (std::vector<GlobalId>{3, 1, 2}));
  EXPECT_TRUE(same_bits(s.position[0], position_of(3)));
  EXPECT_TRUE(same_bits(s.radius[1], radius_of(1)));
  ASSERT_EQ(s.pairs.size(), 2u);  // (1,2) and (2,3) among the pairs (j, j+1)
  EXPECT_THROW(read_snapshot(MPI_COMM_WORLD, path, {kN}), std::runtime_error);

  const SnapshotFile all = read_snapshot(MPI_COMM_WORLD, path);
  const SnapshotFile big =
      select_particles(all, [](const SnapshotFile& f, std::size_t row) { return f.gid[row] >= kN - 5; });
  EXPECT_EQ(big.size(), 5u);
  EXPECT_EQ(big.pairs.size(), 4u);  // links (j, j+1) for j = N-5..N-2; (0, N-1) loses gid 0
}

TEST(Snapshot, XdmfNamesTheDatasetsAndSizes) {
  SharedTempDir dir;
  const std::string path = dir.file("frame_0007.h5");
  write_known_snapshot_on_two_ranks(path, true);
  const std::string xmf_path = xdmf_path(path);
  EXPECT_EQ(xmf_path, dir.file("frame_0007.xmf"));
  const std::string x = read_text(xmf_path);
  EXPECT_EQ(x.rfind("<?xml", 0), 0u);
  EXPECT_EQ(count_of(x, "<Grid "), 2u);
  EXPECT_EQ(count_of(x, "</Grid>"), 2u);
  EXPECT_EQ(count_of(x, "<Attribute "), count_of(x, "</Attribute>"));
  EXPECT_EQ(count_of(x, "<DataItem "), count_of(x, "</DataItem>"));
  EXPECT_NE(x.find("TopologyType=\"Polyvertex\" NumberOfElements=\"37\""), std::string::npos);
  EXPECT_NE(x.find("TopologyType=\"Polyline\" NumberOfElements=\"37\" NodesPerElement=\"2\""), std::string::npos);
  for (const char* ds : {"/particles/position", "/particles/radius", "/particles/gid", "/particles/velocity",
                         "/particles/omega", "/pairs/endpoints", "/pairs/connectivity", "/pairs/kind", "/pairs/force"})
    EXPECT_NE(x.find(std::string("frame_0007.h5:") + ds), std::string::npos) << ds;
  EXPECT_NE(x.find("Dimensions=\"37 3\""), std::string::npos);
  EXPECT_NE(x.find("Dimensions=\"74 3\""), std::string::npos);  // 2M endpoints
  EXPECT_FALSE(fs::exists(xmf_path + ".tmp"));
#ifdef JAMFLOW_PYTHON
  // Independent check with a real XML parser and h5py: every DataItem names an existing
  // dataset whose shape equals the declared Dimensions.
  if (world_rank() == 0) {
    const std::string cmd = std::string(JAMFLOW_PYTHON) + " " + JAMFLOW_SOURCE_DIR + "/tests/io/check_xdmf.py " +
                            xmf_path;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
#endif
}

TEST(Snapshot, InvalidInputThrowsEverywhereAndLeavesNoFile) {
  SharedTempDir dir;
  const std::string path = dir.file("bad.h5");
  const ParticleStore store = owned_particles(world_rank(), world_size());
  PairRecords pairs;
  if (world_rank() == world_size() - 1) pairs.push_back(5, 2, 0, {}, 0.0, {});
  SnapshotData data;
  data.particles = ParticleView::owned(store);
  data.pairs = &pairs;
  EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, path, data), std::invalid_argument);
  // gids that are not a permutation (every rank claims gid 0 as well)
  ParticleStore dup = store;
  dup.n_owned = 0;
  dup.gid.clear();
  dup.radius.clear();
  dup.position.clear();
  dup.velocity.clear();
  dup.omega.clear();
  dup.push_back(0, 1.0, {});
  dup.push_back(world_rank() + 1, 1.0, {});
  dup.n_owned = 2;
  data.particles = ParticleView::owned(dup);
  data.pairs = nullptr;
  if (world_size() > 1) {
    EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, path, data), std::invalid_argument);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_FALSE(fs::exists(xdmf_path(path)));
}

// ----------------------------------------------------------------- interrupted writes

TEST(AtomicWrite, WriterDestroyedWithoutCloseLeavesNoFile) {
  SharedTempDir dir;
  const std::string path = dir.file("interrupted.h5");
  {
    H5Writer w(MPI_COMM_WORLD, path);
    std::vector<std::int64_t> gids{world_rank()};
    const double v = 1.5;
    w.write_rows_by_gid("x", gids, &v, 1);
    MPI_Barrier(MPI_COMM_WORLD);
    EXPECT_TRUE(fs::exists(path + ".tmp"));  // the data go to the temporary only
    EXPECT_FALSE(fs::exists(path));
  }  // no close(): as if an exception unwound the writer
  MPI_Barrier(MPI_COMM_WORLD);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(AtomicWrite, KilledBeforeRenameKeepsThePreviousFile) {
  SharedTempDir dir;
  const std::string path = dir.file("keep.h5");
  write_known_snapshot(MPI_COMM_WORLD, path, true);
  {
    H5Writer w(MPI_COMM_WORLD, path);
    w.attribute("strain", 99.0);
    w.close_without_commit_for_testing();  // a run killed between close and rename
  }
  MPI_Barrier(MPI_COMM_WORLD);
  EXPECT_TRUE(fs::exists(path + ".tmp"));
  expect_known_snapshot(read_snapshot(MPI_COMM_WORLD, path), true);  // old frame intact
  {
    H5Writer w(MPI_COMM_WORLD, path);
    w.attribute("strain", 99.0);
  }  // destroyed without close
  expect_known_snapshot(read_snapshot(MPI_COMM_WORLD, path), true);
}

TEST(AtomicWrite, StaleTemporariesAreRemovedAndFinalNamesKept) {
  // What a kill -9 leaves (docs/output-formats.md, "Atomic writing"): temporaries of text and
  // HDF5 writes and the HDF5 writer's reserve, in the run folder and in snapshots/.
  SharedTempDir dir;
  if (world_rank() == 0) {
    ensure_directory(dir.file("snapshots"));
    const std::vector<std::string> stale{"checkpoint.h5.tmp", "checkpoint.h5.tmp.room", "rheology.csv.tmp",
                                         "snapshots/snapshot_00003.h5.tmp", "snapshots/snapshot_00003.h5.tmp.room"};
    const std::vector<std::string> kept{"checkpoint.h5", "rheology.csv", "notes.tmpx",
                                        "tmp",           ".tmp",         "snapshots/snapshot_00002.h5"};
    for (const auto& name : stale) std::ofstream(dir.file(name)) << "half";
    for (const auto& name : kept) std::ofstream(dir.file(name)) << "whole";
    EXPECT_EQ(remove_stale_temporaries(dir.file("")), static_cast<int>(stale.size()));
    for (const auto& name : stale) EXPECT_FALSE(fs::exists(dir.file(name))) << name;
    for (const auto& name : kept) EXPECT_EQ(read_text(dir.file(name)), "whole") << name;
    EXPECT_EQ(remove_stale_temporaries(dir.file("")), 0);
    EXPECT_EQ(remove_stale_temporaries(dir.file("no_such_folder")), 0);
  }
}

TEST(AtomicWrite, TextFileAndCsvTable) {
  SharedTempDir dir;
  const std::string r = std::to_string(world_rank());
  const std::string text_path = dir.file("note" + r + ".txt");
  write_file_atomically(text_path, "first\n");
  write_file_atomically(text_path, "second line\n");
  EXPECT_EQ(read_text(text_path), "second line\n");
  EXPECT_FALSE(fs::exists(text_path + ".tmp"));
  EXPECT_THROW(write_file_atomically(dir.file("no/such/dir/x.txt"), "x"), std::runtime_error);

  const std::string csv = dir.file("rheology" + r + ".csv");
  {
    AtomicCsvTable t(csv, {"strain", "eta_r"});
    t.append_row({0.0, 0.1});
    EXPECT_EQ(read_text(csv), "strain,eta_r\n0,0.10000000000000001\n");
    t.append_row({0.5, 2.0});
    t.append_row({1.0, 1.0 / 3.0});
    EXPECT_THROW(t.append_row({1.0}), std::invalid_argument);
    EXPECT_THROW(t.append_row_text({"a,b", "c"}), std::invalid_argument);
  }
  EXPECT_EQ(read_text(csv), "strain,eta_r\n0,0.10000000000000001\n0.5,2\n1,0.33333333333333331\n");
  EXPECT_FALSE(fs::exists(csv + ".tmp"));
  // Restart from a checkpoint at strain 0.5: later rows are dropped, new ones appended.
  AtomicCsvTable resumed = AtomicCsvTable::resume(csv, {"strain", "eta_r"}, 0.5);
  EXPECT_EQ(resumed.n_rows(), 2u);
  resumed.append_row({0.75, 3.0});
  EXPECT_EQ(read_text(csv), "strain,eta_r\n0,0.10000000000000001\n0.5,2\n0.75,3\n");
  EXPECT_THROW(AtomicCsvTable::resume(csv, {"strain", "eta"}, 1.0), std::runtime_error);
  EXPECT_EQ(std::stod(format_double_exact(0.1)), 0.1);

  const std::string nested = dir.file("a" + r + "/b/c");
  ensure_directory(nested);
  ensure_directory(nested);
  EXPECT_TRUE(fs::is_directory(nested));
  EXPECT_THROW(ensure_directory(text_path), std::runtime_error);
}

// --------------------------------------------------------------- generic H5Writer/Reader

TEST(H5File, ConcatenatedRowsAndAttributes) {
  SharedTempDir dir;
  const std::string path = dir.file("generic.h5");
  const int rank = world_rank(), size = world_size();
  std::vector<double> mine;  // rank r writes r + 1 rows of 2 columns: (100 r + i, -i)
  for (int i = 0; i <= rank; ++i) {
    mine.push_back(100.0 * rank + i);
    mine.push_back(-i);
  }
  {
    H5Writer w(MPI_COMM_WORLD, path);
    w.write_concat("checkpoint/rows", mine.data(), rank + 1, 2);
    w.attribute("dt", 0.015625, "checkpoint");
    w.attribute("seed", std::int64_t{-42}, "checkpoint");
    w.attribute("note", std::string("hello, world"), "checkpoint");
    w.attribute("empty", std::string());
    if (size > 1) {
      EXPECT_THROW(w.attribute("bad", static_cast<double>(rank)), std::invalid_argument);
    }
    w.close();
  }
  H5Reader r(MPI_COMM_WORLD, path);
  std::vector<double> expected;
  for (int q = 0; q < size; ++q)
    for (int i = 0; i <= q; ++i) {
      expected.push_back(100.0 * q + i);
      expected.push_back(-i);
    }
  EXPECT_EQ(r.read_double("checkpoint/rows"), expected);
  EXPECT_EQ(r.shape("checkpoint/rows"), (std::vector<std::uint64_t>{expected.size() / 2, 2}));
  EXPECT_EQ(r.read_own_rows_double("checkpoint/rows"), mine);
  std::vector<std::int64_t> per_rank;
  for (int q = 0; q < size; ++q) per_rank.push_back(q + 1);
  EXPECT_EQ(r.rows_per_rank("checkpoint/rows"), per_rank);
  EXPECT_EQ(r.attribute_double("dt", "checkpoint"), 0.015625);
  EXPECT_EQ(r.attribute_int64("seed", "checkpoint"), -42);
  EXPECT_EQ(r.attribute_string("note", "checkpoint"), "hello, world");
  EXPECT_EQ(r.attribute_string("empty"), "");
  EXPECT_FALSE(r.has_attribute("bad"));
  if (size > 1) {
    H5Reader alone(MPI_COMM_SELF, path);
    EXPECT_THROW(alone.read_own_rows_double("checkpoint/rows"), std::runtime_error);
  }
}

TEST(H5File, RowsByGidWithDuplicatesAreRejected) {
  SharedTempDir dir;
  H5Writer w(MPI_COMM_WORLD, dir.file("dup.h5"));
  std::vector<std::int64_t> gids{0};  // every rank claims row 0
  const std::int64_t v = 7;
  if (world_size() > 1) {
    EXPECT_THROW(w.write_rows_by_gid("x", gids, &v, 1), std::invalid_argument);
  } else {
    w.write_rows_by_gid("x", gids, &v, 1);
    EXPECT_THROW(w.write_rows_by_gid("x", gids, &v, 1), std::invalid_argument);  // twice
  }
  std::vector<std::int64_t> out_of_range{-1};
  EXPECT_THROW(w.write_rows_by_gid("y", out_of_range, &v, 1), std::invalid_argument);
}

TEST(H5File, MissingFileDatasetAndAttributeNameThemselves) {
  SharedTempDir dir;
  const std::string missing = dir.file("nothing.h5");
  try {
    read_snapshot(MPI_COMM_WORLD, missing);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string path = dir.file("partial.h5");
  {
    H5Writer w(MPI_COMM_WORLD, path);
    w.attribute("strain", 0.0);
    w.close();
  }
  H5Reader r(MPI_COMM_WORLD, path);
  EXPECT_FALSE(r.has_dataset("particles/gid"));
  try {
    r.read_int64("particles/gid");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("particles/gid"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  try {
    r.attribute_double("shift");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("shift"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_snapshot(MPI_COMM_WORLD, path), std::runtime_error);
}

TEST(H5File, DamagedFilesAreBadInputInOneLineWithHdf5sReason) {
  // Empty, truncated and not HDF5 at all: InputError naming the file, with HDF5's innermost
  // message, and (printing off, as the command line sets it) nothing from HDF5 on stderr.
  SharedTempDir dir;
  const std::string good = dir.file("good.h5");
  {
    H5Writer w(MPI_COMM_WORLD, good);
    std::vector<std::int64_t> gids;
    std::vector<double> values;
    for (GlobalId g = world_rank(); g < kN; g += world_size()) {
      gids.push_back(g);
      values.push_back(radius_of(g));
    }
    w.write_rows_by_gid("particles/radius", gids, values.data(), 1);
    w.close();
  }
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    bytes = s.str();
  }
  const std::vector<std::pair<std::string, std::string>> damaged = {{"empty.h5", ""},
                                                                    {"truncated.h5", bytes.substr(0, bytes.size() / 2)},
                                                                    {"text.h5", "[particles]\ncount = 3\n"}};
  const std::vector<std::string> reasons = {"file signature not found", "truncated file", "file signature not found"};
  for (std::size_t k = 0; k < damaged.size(); ++k) {
    const std::string path = dir.file(damaged[k].first);
    if (world_rank() == 0) std::ofstream(path, std::ios::binary) << damaged[k].second;
    MPI_Barrier(MPI_COMM_WORLD);
    set_hdf5_error_printing(false);
    ::testing::internal::CaptureStderr();
    std::string what;
    try {
      H5Reader r(MPI_COMM_WORLD, path);
    } catch (const jamflow::InputError& e) {
      what = e.what();
    }
    const std::string printed = ::testing::internal::GetCapturedStderr();
    set_hdf5_error_printing(true);
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(reasons[k]), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(printed, "");
  }
  // With printing on (the library's default, `jamflow run --verbose`) HDF5 shows its stack.
  ::testing::internal::CaptureStderr();
  EXPECT_THROW(H5Reader(MPI_COMM_WORLD, dir.file("empty.h5")), jamflow::InputError);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("HDF5-DIAG"), std::string::npos);
}
