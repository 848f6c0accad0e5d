#include "jamflow/neighbour/pair_list.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace jamflow::neighbour {

namespace {

/// Cell grid over the box with edges >= the list range.
struct CellGrid {
  int n[3] = {1, 1, 1};
  double w[3] = {0, 0, 0};

  CellGrid(const Box& box, double range) {
    for (int d = 0; d < 3; ++d) {
      n[d] = std::max(1, static_cast<int>(std::floor(box.length(d) / range)));
      w[d] = box.length(d) / n[d];
    }
  }
  int count() const { return n[0] * n[1] * n[2]; }
  static int wrap(int i, int m) {
    i %= m;
    return i < 0 ? i + m : i;
  }
  int id(int cx, int cy, int cz) const { return (wrap(cx, n[0]) * n[1] + cy) * n[2] + wrap(cz, n[2]); }
  int coord(double x, int d) const { return std::min(n[d] - 1, std::max(0, static_cast<int>(std::floor(x / w[d])))); }

  /// Cells that can hold a particle within range of a point of cell (cx, cy, cz),
  /// including those seen through the sheared y boundary: an image row reached by
  /// crossing k boxes in y is displaced by k*shift in x, so the x window moves by -k*shift.
  std::vector<int> stencil(int cx, int cy, int cz, double shift) const {
    std::vector<int> cells;
    for (int dy = -1; dy <= 1; ++dy) {
      const int row = cy + dy;
      const int k = row >= n[1] ? 1 : (row < 0 ? -1 : 0);
      const int wrapped_row = wrap(row, n[1]);
      int x_lo = cx - 1, x_hi = cx + 1;
      if (k != 0) {
        x_lo = static_cast<int>(std::floor(((cx - 1) * w[0] - k * shift) / w[0]));
        x_hi = static_cast<int>(std::floor(((cx + 2) * w[0] - k * shift) / w[0]));
      }
      x_hi = std::min(x_hi, x_lo + n[0] - 1);  // one period covers every column
      for (int x = x_lo; x <= x_hi; ++x)
        for (int dz = -1; dz <= 1; ++dz) cells.push_back(id(x, wrapped_row, cz + dz));
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
  }
};

}  // namespace

VerletList::VerletList(double max_range, double skin) : max_range_(max_range), skin_(skin) {
  if (!(max_range > 0.0)) throw std::invalid_argument("neighbour: pair range must be > 0");
  if (!(skin > 0.0)) throw std::invalid_argument("neighbour.skin: must be > 0");
}

void VerletList::check_box(const Box& box) const {
  if (box.min_length() <= 2.0 * list_range()) {
    std::ostringstream msg;
    msg << "neighbour: box edge " << box.min_length() << " a is not larger than twice the pair-list range "
        << list_range() << " a (interaction range + skin); use more particles, a smaller skin or a "
        << "shorter attraction cut-off";
    throw std::invalid_argument(msg.str());
  }
}

void VerletList::build(const LeesEdwards& le, const ParticleStore& s, const PairRange& range) {
  check_box(le.box());
  const CellGrid grid(le.box(), list_range());
  // Bin all local particles (owned and ghosts) with a counting sort.
  const std::size_t n = s.size();
  std::vector<int> cell_of(n), start(grid.count() + 1, 0), members(n);
  for (std::size_t p = 0; p < n; ++p) {
    const Vec3& x = s.position[p];
    cell_of[p] = grid.id(grid.coord(x.x, 0), grid.coord(x.y, 1), grid.coord(x.z, 2));
    ++start[cell_of[p] + 1];
  }
  for (int c = 0; c < grid.count(); ++c) start[c + 1] += start[c];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t p = 0; p < n; ++p) members[fill[cell_of[p]]++] = static_cast<int>(p);
  }
  pairs_.clear();
  std::vector<std::vector<int>> stencil_cache(grid.count());
  for (std::size_t i = 0; i < s.n_owned; ++i) {
    const Vec3& xi = s.position[i];
    const int c = cell_of[i];
    auto& st = stencil_cache[c];
    if (st.empty()) st = grid.stencil(grid.coord(xi.x, 0), grid.coord(xi.y, 1), grid.coord(xi.z, 2), le.shift());
    for (int nc : st)
      for (int m = start[nc]; m < start[nc + 1]; ++m) {
        const auto j = static_cast<std::size_t>(members[m]);
        if (j == i) continue;
        // Owned-owned pairs once (lower gid finds it); owned-ghost pairs once per rank.
        if (j < s.n_owned && s.gid[j] < s.gid[i]) continue;
        const double cut = range(s.radius[i], s.radius[j]) + skin_;
        if (norm2(le.minimum_image(xi, s.position[j]).r) >= cut * cut) continue;
        const bool i_first = s.gid[i] < s.gid[j];
        pairs_.push_back(i_first ? Pair{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)}
                                 : Pair{static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(i)});
      }
  }
  // Deterministic order independent of cell traversal: by (gid_i, gid_j).
  std::sort(pairs_.begin(), pairs_.end(), [&](const Pair& a, const Pair& b) {
    return s.gid[a.i] != s.gid[b.i] ? s.gid[a.i] < s.gid[b.i] : s.gid[a.j] < s.gid[b.j];
  });
}

bool shell_exhausted(double d, double abs_strain, double range, double shell, double slack) {
  return 2.0 * d + abs_strain * (range + 2.0 * d) >= shell - slack;
}

bool VerletList::needs_rebuild(double d, double abs_strain) const {
  // A step moves particles by about disp_max: 5 % of the skin is ample slack.
  return shell_exhausted(d, abs_strain, max_range_, skin_, 0.05 * skin_);
}

void DisplacementTracker::reset(std::size_t n_owned) {
  acc_.assign(n_owned, Vec3{});
  abs_strain_ = 0.0;
}

double DisplacementTracker::global_max_displacement(MPI_Comm comm) const {
  double local = 0.0, global = 0.0;
  for (const Vec3& d : acc_) local = std::max(local, norm2(d));
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, comm);
  return std::sqrt(global);
}

}  // namespace jamflow::neighbour
