#pragma once
// Shared scaffolding of the tests/physics tests: a distributed system built the way the engine
// builds it (Domain -> pair states -> resistance system), and the INDEPENDENT serial references
// computed on rank 0 from the whole configuration by brute force over all pairs (minimum image,
// no cells, no ranks, no ghosts), with the pair kernels of include/jamflow/interactions.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include "jamflow/dynamics/domain.hpp"
#include "jamflow/hydro/assembly.hpp"
#include "jamflow/hydro/resistance_system.hpp"
#include "jamflow/pairs/pair_state.hpp"
#include "jamflow/particles/initial_configuration.hpp"
#include "jamflow/stress/stress.hpp"

namespace jamflow::physics_test {

inline int comm_rank(MPI_Comm c = MPI_COMM_WORLD) {
  int r = 0;
  MPI_Comm_rank(c, &r);
  return r;
}
inline int comm_size(MPI_Comm c = MPI_COMM_WORLD) {
  int s = 1;
  MPI_Comm_size(c, &s);
  return s;
}

constexpr double kSkin = 0.4;

/// Largest pair range over the radii of a bidisperse configuration (1 and `large`).
inline double max_pair_range(const pairs::InteractionModel& m, double large) {
  return std::max({m.pair_range(1.0, 1.0), m.pair_range(1.0, large), m.pair_range(large, large)});
}

inline neighbour::PairRange pair_range_of(const pairs::InteractionModel& m) {
  return [m](double ai, double aj) { return m.pair_range(ai, aj); };
}

/// Generated configuration (deterministic, identical on every rank), optionally compressed
/// afterwards by scaling positions and box by `compression` (< 1 creates overlaps).
inline Configuration compressed_configuration(std::size_t n, double phi, double compression, std::uint64_t seed) {
  InitSpec spec;
  spec.count = n;
  spec.volume_fraction = phi;
  spec.seed = seed;
  Configuration c = generate_configuration(spec);
  if (compression != 1.0) {
    c.box.lx *= compression;
    c.box.ly *= compression;
    c.box.lz *= compression;
    for (Vec3& x : c.position) x = compression * x;
  }
  return c;
}

/// The engine's view of one configuration on this rank.
struct DistributedSystem {
  LeesEdwards le;
  pairs::InteractionModel model;
  dynamics::Domain domain;
  ParticleStore store;
  pairs::ContactBook contacts;
  std::vector<char> in_matrix;
  std::vector<pairs::PairState> pairs;

  DistributedSystem(const Configuration& c, const pairs::InteractionModel& m)
      : le(c.box, c.strain), model(m),
        domain(MPI_COMM_WORLD, c.box, max_pair_range(m, 1.4), kSkin, /*repartition_threshold=*/1e9) {
    domain.distribute(c, store);
    rebuild();
  }
  void rebuild() {
    domain.rebuild(le, store, contacts, pair_range_of(model));
    evaluate();
  }
  void evaluate() {
    in_matrix = pairs::matrix_pairs(le, store, domain.pairs(), model, kSkin);
    pairs = pairs::evaluate_pairs(le, store, domain.pairs(), in_matrix, model);
  }
  void assemble(hydro::ResistanceSystem& sys) const {
    sys.set_structure(static_cast<PetscInt>(store.n_owned), static_cast<PetscInt>(domain.first_block()),
                      hydro::block_structure(store, domain.pairs(), in_matrix, domain.block_index()));
    hydro::assemble_resistance(sys, store, pairs, domain.block_index(), model.drag);
  }
};

/// Gathers `width` doubles per owned particle onto rank 0 as a table indexed by gid
/// (n_global x width); empty on the other ranks. Every gid must arrive exactly once.
inline std::vector<double> gather_by_gid(const ParticleStore& s, const std::vector<double>& per_owned, int width,
                                         std::size_t n_global) {
  const int size = comm_size();
  std::vector<long long> gids(s.gid.begin(), s.gid.begin() + static_cast<std::ptrdiff_t>(s.n_owned));
  int n = static_cast<int>(gids.size());
  std::vector<int> counts(size), displs(size, 0), vcounts(size), vdispls(size, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  for (int p = 0; p < size; ++p) {
    displs[p] = total;
    vcounts[p] = counts[p] * width;
    vdispls[p] = total * width;
    total += counts[p];
  }
  const bool root = comm_rank() == 0;
  std::vector<long long> all_gid(root ? total : 0);
  std::vector<double> all_val(root ? static_cast<std::size_t>(total) * width : 0);
  MPI_Gatherv(gids.data(), n, MPI_LONG_LONG, all_gid.data(), counts.data(), displs.data(), MPI_LONG_LONG, 0,
              MPI_COMM_WORLD);
  MPI_Gatherv(per_owned.data(), n * width, MPI_DOUBLE, all_val.data(), vcounts.data(), vdispls.data(), MPI_DOUBLE, 0,
              MPI_COMM_WORLD);
  if (!root) return {};
  if (static_cast<std::size_t>(total) != n_global) throw std::runtime_error("gather_by_gid: particle count mismatch");
  std::vector<double> table(n_global * width, 0.0);
  std::vector<char> seen(n_global, 0);
  for (int k = 0; k < total; ++k) {
    const auto g = static_cast<std::size_t>(all_gid[k]);
    if (g >= n_global || seen[g]) throw std::runtime_error("gather_by_gid: gid missing or owned twice");
    seen[g] = 1;
    std::copy_n(all_val.begin() + static_cast<std::ptrdiff_t>(k) * width, width,
                table.begin() + static_cast<std::ptrdiff_t>(g) * width);
  }
  return table;
}

// ---- serial brute-force references ----------------------------------------------------------

/// One pair of the whole configuration, found by brute force (minimum image).
struct ReferencePair {
  std::size_t i, j;  ///< gids, i < j
  Vec3 r, n;
  double h, gap;
  bool lubricated, contact, repulsive;
  interactions::ResistanceCoefficients coef;
  interactions::PairBlocks blocks;
};

/// All interacting pairs, each once. Lubrication for 0 < h < cut-off gap (method 2.1); the
/// contact dashpot (method 3.3) for h <= 0 with the full tangential structure; repulsion within
/// the lubrication cut-off (the engine's choice, docs/interactions.md).
inline std::vector<ReferencePair> reference_pairs(const Configuration& c, const pairs::InteractionModel& m) {
  const LeesEdwards le(c.box, c.strain);
  const auto dash = interactions::dashpot_factors(m.contact, m.lubrication);
  std::vector<ReferencePair> out;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      const double ai = c.radius[i], aj = c.radius[j];
      ReferencePair p{};
      p.i = i;
      p.j = j;
      p.r = le.minimum_image(c.position[i], c.position[j]).r;
      const double d = norm(p.r);
      p.n = p.r / d;
      p.h = 2.0 * d / (ai + aj) - 2.0;
      p.gap = d - ai - aj;
      const double hcut = interactions::lubrication_cutoff_gap(ai, aj, m.max_gap);
      p.contact = p.h <= 0.0;
      p.lubricated = !p.contact && p.h < hcut && m.lubrication != interactions::LubricationModel::none;
      p.repulsive = m.repulsion && p.h < hcut;
      if (!(p.lubricated || p.contact || p.repulsive)) continue;
      if (p.lubricated || p.contact) {
        const auto f = p.contact ? dash : interactions::lubrication_factors(p.h, m.regularisation);
        p.coef = interactions::scale(interactions::bare_coefficients(ai, aj), f);
        p.blocks = interactions::pair_resistance(p.coef, p.n,
                                                 p.contact ? interactions::LubricationModel::tangential
                                                           : m.lubrication);
      }
      out.push_back(p);
    }
  return out;
}

using BlockKey = std::pair<std::size_t, std::size_t>;  // (row gid, column gid)

/// R_FU by gid blocks: one-body drag (method 2.4) plus the four blocks of every pair.
inline std::map<BlockKey, interactions::Block6> reference_blocks(const Configuration& c,
                                                                 const std::vector<ReferencePair>& ps, double drag) {
  std::map<BlockKey, interactions::Block6> R;
  for (std::size_t i = 0; i < c.size(); ++i) {
    interactions::Block6 d{};
    const double a = c.radius[i];
    for (int k = 0; k < 3; ++k) {
      d[k * 6 + k] = drag * a;
      d[(k + 3) * 6 + k + 3] = drag * (4.0 / 3.0) * a * a * a;
    }
    R[{i, i}] = d;
  }
  auto add = [&R](BlockKey key, const interactions::Block6& b) {
    auto& acc = R[key];  // value-initialised to zeros when new
    for (int k = 0; k < 36; ++k) acc[k] += b[k];
  };
  for (const auto& p : ps) {
    if (!(p.lubricated || p.contact)) continue;
    add({p.i, p.i}, p.blocks.ii);
    add({p.i, p.j}, p.blocks.ij);
    add({p.j, p.i}, p.blocks.ji);
    add({p.j, p.j}, p.blocks.jj);
  }
  return R;
}

/// Dense row-major (6N x 6N) copy of a block map.
inline std::vector<double> dense_from_blocks(const std::map<BlockKey, interactions::Block6>& R, std::size_t n) {
  const std::size_t m = 6 * n;
  std::vector<double> a(m * m, 0.0);
  for (const auto& [key, b] : R)
    for (int k = 0; k < 6; ++k)
      for (int l = 0; l < 6; ++l) a[(6 * key.first + k) * m + 6 * key.second + l] = b[k * 6 + l];
  return a;
}

/// Dense Cholesky solve of an SPD row-major system (independent of PETSc).
inline std::vector<double> dense_cholesky_solve(std::vector<double> a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t j = 0; j < n; ++j) {
    double diag = a[j * n + j];
    for (std::size_t k = 0; k < j; ++k) diag -= a[j * n + k] * a[j * n + k];
    if (!(diag > 0.0)) throw std::runtime_error("dense_cholesky_solve: matrix not positive definite");
    a[j * n + j] = std::sqrt(diag);
    for (std::size_t i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (std::size_t k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / a[j * n + j];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < i; ++k) b[i] -= a[i * n + k] * b[k];
    b[i] /= a[i * n + i];
  }
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t k = i + 1; k < n; ++k) b[i] -= a[k * n + i] * b[k];
    b[i] /= a[i * n + i];
  }
  return b;
}

inline double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

inline double max_abs(const SymTensor& t) {
  double m = 0.0;
  for (double x : t.as_array()) m = std::max(m, std::fabs(x));
  return m;
}

}  // namespace jamflow::physics_test
