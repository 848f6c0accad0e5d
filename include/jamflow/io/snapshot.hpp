#pragma once
// Particle snapshots: one parallel HDF5 file per frame plus an XDMF sidecar for ParaView
// (layout in docs/output-formats.md). Files are identical whatever the rank count, except
// for the order of the pair rows (rank order).
#include <mpi.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/geometry/vec3.hpp"
#include "jamflow/particles/particle_store.hpp"

namespace jamflow::io {

/// Scalars describing a frame (root-group attributes of the file).
struct SnapshotFrame {
  double strain = 0.0;      ///< cumulative shear strain gamma
  double shift = 0.0;       ///< Lees-Edwards offset of the image above, in [0, lx)
  double time = 0.0;        ///< in the time unit of docs/conventions.md
  double shear_rate = 0.0;  ///< current shear rate (varies in stress-controlled runs)
  Box box;
  std::int64_t step = 0;
};

/// Non-owning view of this rank's OWNED particles (n entries each).
struct ParticleView {
  const GlobalId* gid = nullptr;
  const double* radius = nullptr;
  const Vec3* position = nullptr;
  const Vec3* velocity = nullptr;
  const Vec3* omega = nullptr;
  std::size_t n = 0;
  /// The first store.n_owned entries of a store.
  static ParticleView owned(const ParticleStore& store);
};

/// Pair records of one rank (each pair on exactly one rank). Convention: gids[k][0] <
/// gids[k][1]; force[k] acts on particle gids[k][0]; separation[k] is the minimum-image
/// vector from particle gids[k][0] to particle gids[k][1] (so x0 + separation is the
/// image of particle 1 next to particle 0, also across the Lees-Edwards boundary).
struct PairRecords {
  /// Name of each kind value (the force kinds of the run, pairs/kinds.hpp; attribute
  /// /pairs kind_names, comma-separated). Empty: kinds are not checked against names.
  std::vector<std::string> kind_names;
  std::vector<std::array<GlobalId, 2>> gids;
  std::vector<std::int32_t> kind;  ///< index into kind_names
  std::vector<Vec3> force;
  std::vector<double> normal_force;  ///< magnitude of the normal part of force
  std::vector<Vec3> separation;

  std::size_t size() const { return gids.size(); }
  void push_back(GlobalId lower, GlobalId upper, std::int32_t k, const Vec3& f, double fn, const Vec3& r) {
    gids.push_back({lower, upper});
    kind.push_back(k);
    force.push_back(f);
    normal_force.push_back(fn);
    separation.push_back(r);
  }
};

struct SnapshotData {
  SnapshotFrame frame;
  ParticleView particles;
  const PairRecords* pairs = nullptr;  ///< nullptr: no /pairs group, no pair grid in the XDMF
};

/// Collective over `comm`. Writes `path` (via path + ".tmp" and rename) and its XDMF
/// sidecar xdmf_path(path). The owned gids of all ranks must be a permutation of 0..N-1.
/// Throws std::invalid_argument for inconsistent input (on every rank). `before_write`: the
/// writer's test seam (H5Writer).
void write_snapshot(MPI_Comm comm, const std::string& path, const SnapshotData& data,
                    std::function<void()> before_write = {});

/// "<stem>.xmf" for "<stem>.h5", otherwise path + ".xmf".
std::string xdmf_path(const std::string& path);

/// A snapshot as read back: particle arrays indexed by row (row k has gid[k]).
struct SnapshotFile {
  SnapshotFrame frame;
  std::vector<GlobalId> gid;
  std::vector<double> radius;
  std::vector<Vec3> position, velocity, omega;
  bool has_pairs = false;
  PairRecords pairs;  ///< all ranks' pairs, in the writers' rank order
  std::size_t size() const { return gid.size(); }
};

/// Collective read: every rank gets the whole file. Missing file or dataset ->
/// std::runtime_error naming the file and the dataset.
SnapshotFile read_snapshot(MPI_Comm comm, const std::string& path);

/// Same, keeping only particles whose gid is in `gids` (in that order) and the pairs whose
/// two particles both are kept. Unknown gid -> std::runtime_error.
SnapshotFile read_snapshot(MPI_Comm comm, const std::string& path, const std::vector<GlobalId>& gids);

/// Keeps the particles for which keep(file, row) is true (and the pairs among them).
SnapshotFile select_particles(const SnapshotFile& file,
                              const std::function<bool(const SnapshotFile&, std::size_t)>& keep);

}  // namespace jamflow::io
