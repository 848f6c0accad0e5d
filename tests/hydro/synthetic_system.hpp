#pragma once
// Deterministic "lubrication-like" SPD block system for the hydro tests and measurements:
// each pair (i, j) adds K to blocks (i,i), (j,j) and -K to (i,j), (j,i), every particle gets a
// drag d*I6 on its diagonal (toolchain.md section 5). K = s [[P + (I-P)/2, 0.1 [e]x], [(0.1 [e]x)^T,
// 0.4 P + 0.8 (I-P)]] with P = e e^T; K is built from its upper triangle so it is exactly symmetric.
// Nothing here depends on the rank count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "jamflow/hydro/resistance_system.hpp"

namespace jamflow::hydro::testing {

inline int comm_rank() {
  int r = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &r);
  return r;
}
inline int comm_size() {
  int s = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &s);
  return s;
}

// ||x - ref|| / ||ref|| over the distributed vectors whose local parts are given (collective).
inline double global_relative_difference(const std::vector<double>& x, const std::vector<double>& ref) {
  double local[2] = {0.0, 0.0}, total[2] = {0.0, 0.0};
  for (std::size_t k = 0; k < ref.size(); ++k) {
    local[0] += (x[k] - ref[k]) * (x[k] - ref[k]);
    local[1] += ref[k] * ref[k];
  }
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  return std::sqrt(total[0] / total[1]);
}

// Small deterministic generator (64-bit LCG, Knuth's constants) so the system is reproducible.
class Lcg {
 public:
  explicit Lcg(std::uint64_t seed) : state_(seed) {}
  double uniform() {  // [0, 1)
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state_ >> 11) * (1.0 / 9007199254740992.0);
  }
  std::uint64_t below(std::uint64_t n) { return static_cast<std::uint64_t>(uniform() * static_cast<double>(n)); }

 private:
  std::uint64_t state_;
};

struct Pair {
  PetscInt i, j;
  Block6 k;
};

inline Block6 pair_block(const std::array<double, 3>& e, double s) {
  Block6 k{};
  auto at = [&k](int r, int c) -> double& { return k[static_cast<std::size_t>(6 * r + c)]; };
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      const double p = e[a] * e[b], id = a == b ? 1.0 : 0.0;
      at(a, b) = s * (p + 0.5 * (id - p));
      at(3 + a, 3 + b) = s * (0.4 * p + 0.8 * (id - p));
    }
  }
  // [e]x : row a, column b, upper-right 3x3 block (force from Omega coupling).
  const double ex[3][3] = {{0, -e[2], e[1]}, {e[2], 0, -e[0]}, {-e[1], e[0], 0}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) at(a, 3 + b) = s * 0.1 * ex[a][b];
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < r; ++c) at(r, c) = at(c, r);  // mirror: exactly symmetric
  return k;
}

struct SyntheticSystem {
  PetscInt n_particles = 0;
  double drag = 1.0;
  std::vector<Pair> pairs;  // in assembly order

  // Neighbour block columns of every particle including itself, sorted.
  std::vector<std::vector<PetscInt>> columns() const {
    std::vector<std::set<PetscInt>> s(static_cast<std::size_t>(n_particles));
    for (PetscInt i = 0; i < n_particles; ++i) s[i].insert(i);
    for (const auto& p : pairs) {
      s[p.i].insert(p.j);
      s[p.j].insert(p.i);
    }
    std::vector<std::vector<PetscInt>> out;
    for (auto& row : s) out.emplace_back(row.begin(), row.end());
    return out;
  }
};

// A chain (i, i+1) keeps the pair graph connected, plus `extra_per_particle` random partners;
// the first `n_stiff` pairs are multiplied by `stiff_factor` (mimicking 1/h lubrication).
inline SyntheticSystem make_synthetic(PetscInt n, double drag, int extra_per_particle = 2, int n_stiff = 0,
                                      double stiff_factor = 1000.0, std::uint64_t seed = 20261212) {
  SyntheticSystem sys;
  sys.n_particles = n;
  sys.drag = drag;
  Lcg rng(seed);
  std::set<std::pair<PetscInt, PetscInt>> seen;
  auto add_pair = [&](PetscInt i, PetscInt j) {
    if (i == j) return;
    auto key = std::minmax(i, j);
    if (!seen.insert(key).second) return;
    std::array<double, 3> e{};
    double len = 0;
    do {
      for (auto& c : e) c = 2.0 * rng.uniform() - 1.0;
      len = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    } while (len < 1e-3 || len > 1.0);
    for (auto& c : e) c /= len;
    const double s = 1.0 + rng.uniform();
    sys.pairs.push_back({key.first, key.second, pair_block(e, s)});
  };
  for (PetscInt i = 0; i + 1 < n; ++i) add_pair(i, i + 1);
  for (PetscInt i = 0; i < n; ++i)
    for (int k = 0; k < extra_per_particle; ++k) add_pair(i, static_cast<PetscInt>(rng.below(n)));
  for (int p = 0; p < n_stiff && p < static_cast<int>(sys.pairs.size()); ++p)
    for (auto& v : sys.pairs[p].k) v *= stiff_factor;
  return sys;
}

inline Block6 negated(const Block6& b) {
  Block6 out{};
  for (std::size_t k = 0; k < b.size(); ++k) out[k] = -b[k];
  return out;
}

inline Block6 drag_block(double d) {
  Block6 b{};
  for (int a = 0; a < 6; ++a) b[static_cast<std::size_t>(7 * a)] = d;
  return b;
}

// Contiguous block-row ownership: rank r owns [n r / size, n (r+1) / size).
inline std::pair<PetscInt, PetscInt> owned_range(PetscInt n, int rank, int size) {
  return {n * rank / size, n * (rank + 1) / size};
}

// This rank's block rows [lo, hi) of the contiguous ownership; declares their structure
// first if asked (`overlap`: the off-rank blocks of this rank's preconditioner block).
inline std::pair<PetscInt, PetscInt> owned_rows(ResistanceSystem& rs, const SyntheticSystem& sys, MPI_Comm comm,
                                                bool set_structure, const std::vector<PetscInt>& overlap = {}) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  auto [lo, hi] = owned_range(sys.n_particles, rank, size);
  if (set_structure) {
    auto all = sys.columns();
    std::vector<std::vector<PetscInt>> mine(all.begin() + lo, all.begin() + hi);
    rs.set_structure(hi - lo, lo, mine, overlap);
  }
  return {lo, hi};
}

// The additions to the rows [lo, hi): first the drag, then the pair blocks in pair order, so
// that every entry sees the same additions in the same order on any rank count.
template <class Add>
void for_each_owned_addition(const SyntheticSystem& sys, PetscInt lo, PetscInt hi, Add add) {
  auto owned = [lo, hi](PetscInt b) { return b >= lo && b < hi; };
  const Block6 drag = drag_block(sys.drag);
  for (PetscInt i = lo; i < hi; ++i) add(i, i, drag);
  for (const auto& p : sys.pairs) {
    const Block6 minus = negated(p.k);
    if (owned(p.i)) {
      add(p.i, p.i, p.k);
      add(p.i, p.j, minus);
    }
    if (owned(p.j)) {
      add(p.j, p.j, p.k);
      add(p.j, p.i, minus);
    }
  }
}

// Structure + assembly through add_block (MatSetValuesBlocked with ADD_VALUES).
inline void assemble(ResistanceSystem& rs, const SyntheticSystem& sys, MPI_Comm comm, bool set_structure = true,
                     const std::vector<PetscInt>& overlap = {}) {
  const auto [lo, hi] = owned_rows(rs, sys, comm, set_structure, overlap);
  rs.begin_assembly();
  for_each_owned_addition(sys, lo, hi, [&](PetscInt r, PetscInt c, const Block6& b) { rs.add_block(r, c, b); });
  rs.end_assembly();
}

// The same matrix through assemble_all: the row-major values of this rank's structure slots
// (structure_slot), filled in the same order, handed over at once.
inline void assemble_values(ResistanceSystem& rs, const SyntheticSystem& sys, MPI_Comm comm,
                            bool set_structure = true) {
  const auto [lo, hi] = owned_rows(rs, sys, comm, set_structure);
  std::vector<double> values(36 * rs.blocks().structure_blocks(), 0.0);
  for_each_owned_addition(sys, lo, hi, [&](PetscInt r, PetscInt c, const Block6& b) {
    double* v = values.data() + 36 * rs.blocks().structure_slot(r, c);
    for (int k = 0; k < 36; ++k) v[k] += b[k];
  });
  rs.assemble_all(values);
}

// Independent serial dense assembly (row-major, 6N x 6N) in the same addition order.
inline std::vector<double> dense_reference(const SyntheticSystem& sys) {
  const std::size_t n = static_cast<std::size_t>(6 * sys.n_particles);
  std::vector<double> a(n * n, 0.0);
  auto add = [&](PetscInt bi, PetscInt bj, const Block6& b, double sign) {
    for (std::size_t r = 0; r < 6; ++r)
      for (std::size_t c = 0; c < 6; ++c)
        a[(6 * static_cast<std::size_t>(bi) + r) * n + 6 * static_cast<std::size_t>(bj) + c] += sign * b[6 * r + c];
  };
  for (PetscInt i = 0; i < sys.n_particles; ++i) add(i, i, drag_block(sys.drag), 1.0);
  for (const auto& p : sys.pairs) {
    add(p.i, p.i, p.k, 1.0);
    add(p.i, p.j, p.k, -1.0);
    add(p.j, p.j, p.k, 1.0);
    add(p.j, p.i, p.k, -1.0);
  }
  return a;
}

}  // namespace jamflow::hydro::testing
