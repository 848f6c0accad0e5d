#pragma once
// Neighbour search: cell lists over the sheared periodic box with a Verlet skin, giving a
// half pair list (every pair with at least one owned particle, once per rank, oriented
// by global id: i has the lower gid). Distances always come from
// LeesEdwards::minimum_image, so the cell stencil may over-include but never miss.
#include <mpi.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/particles/particle_store.hpp"

namespace jamflow::neighbour {

/// A pair of local particle indices; gid[i] < gid[j].
struct Pair {
  std::uint32_t i = 0, j = 0;
};

/// Interaction cut-off (centre-to-centre distance) of a pair of radii.
using PairRange = std::function<double(double ai, double aj)>;

class VerletList {
 public:
  /// `max_range`: the largest PairRange over the radii present; `skin` > 0.
  VerletList(double max_range, double skin);

  /// Throws std::invalid_argument (one line) if the box is too small for a unique
  /// minimum image at the list range: every edge must exceed 2 (max_range + skin).
  void check_box(const Box& box) const;

  /// Rebuild the list from owned + ghost particles (ghosts must cover list_range()).
  void build(const LeesEdwards& le, const ParticleStore& store, const PairRange& range);

  const std::vector<Pair>& pairs() const { return pairs_; }
  double list_range() const { return max_range_ + skin_; }
  double skin() const { return skin_; }

  /// Whether a pair outside the list at build time may now be within its range, given
  /// the largest non-affine displacement of any particle since the build (global) and the
  /// accumulated |strain| since the build. Bound: |dr| <= 2 d + |dgamma| (r_c + 2 d),
  /// because affine motion changes r only by dgamma * r_y e_x and |r_y| <= r_c + 2 d.
  bool needs_rebuild(double max_nonaffine_displacement, double abs_strain_since_build) const;

 private:
  double max_range_, skin_;
  std::vector<Pair> pairs_;
};

/// Whether a pair may have crossed a shell of width `shell` beyond `range` since the shell was
/// drawn, when no particle moved more than d non-affinely and the box sheared by |strain|:
/// a separation changed by at most 2d + |strain| (range + 2d) on the way in (affine motion
/// changes it by strain r_y, with |r_y| <= the separation). True `slack` (a length) early,
/// because the next step's pair states are evaluated before the test runs again.
bool shell_exhausted(double d, double abs_strain, double range, double shell, double slack);

/// Per-particle non-affine displacement since the last list build (owned particles).
class DisplacementTracker {
 public:
  void reset(std::size_t n_owned);
  void add(std::size_t i, const Vec3& nonaffine_displacement) { acc_[i] += nonaffine_displacement; }
  void add_strain(double d_strain) { abs_strain_ += d_strain < 0 ? -d_strain : d_strain; }
  /// Largest |accumulated displacement| over all ranks (collective).
  double global_max_displacement(MPI_Comm comm) const;
  double abs_strain() const { return abs_strain_; }

 private:
  std::vector<Vec3> acc_;
  double abs_strain_ = 0.0;
};

}  // namespace jamflow::neighbour
