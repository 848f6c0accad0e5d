// Physical plausibility of a configuration read from a file (plausibility.hpp).
#include "jamflow/particles/plausibility.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace jamflow {
namespace {

constexpr double kFarBoxes = 1e6;  // beyond this many box lengths a coordinate is damage
constexpr double kMinVolumeFraction = 1e-3;

std::string number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string box_problem(const Box& b) {
  for (int d = 0; d < 3; ++d)
    if (!(std::isfinite(b.length(d)) && b.length(d) > 0.0))
      return "box edge " + std::string(1, "xyz"[d]) + " = " + number(b.length(d)) + " is not finite and > 0";
  return {};
}

std::string particle_problem(const Configuration& c, std::size_t k, const ParticleName& name) {
  const double a = c.radius[k];
  if (!(std::isfinite(a) && a > 0.0)) return name(k) + ": radius " + number(a) + " is not finite and > 0";
  for (int d = 0; d < 3; ++d) {
    const double x = c.position[k][d];
    if (!std::isfinite(x)) return name(k) + ": coordinate " + number(x) + " is not finite";
    if (std::abs(x) > kFarBoxes * c.box.length(d))
      return name(k) + ": coordinate " + number(x) + " lies more than " + number(kFarBoxes) + " box lengths away";
  }
  return {};
}

/// Cells at least `reach` wide (so that a pair closer than `reach` sits in neighbouring
/// cells), about one particle per cell at most; fewer than 3 cells along an edge become 1,
/// so that the 27 neighbouring cells are always distinct.
struct Cells {
  std::array<int, 3> n{1, 1, 1};
  std::array<double, 3> w{};
  Cells(const Box& box, double reach, std::size_t count) {
    const int cap = std::max(1, static_cast<int>(std::ceil(std::cbrt(static_cast<double>(count)))));
    for (int d = 0; d < 3; ++d) {
      const double fit = std::floor(box.length(d) / reach);
      n[d] = fit >= 3.0 ? std::min(cap, static_cast<int>(std::min(fit, 1e6))) : 1;
      if (n[d] < 3) n[d] = 1;
      w[d] = box.length(d) / n[d];
    }
  }
  int coord(double x, int d) const { return std::clamp(static_cast<int>(std::floor(x / w[d])), 0, n[d] - 1); }
  int wrap(int c, int d) const { return ((c % n[d]) + n[d]) % n[d]; }
  int id(int x, int y, int z) const { return (wrap(x, 0) * n[1] + wrap(y, 1)) * n[2] + wrap(z, 2); }
  int count() const { return n[0] * n[1] * n[2]; }
  /// Offsets to the neighbouring cells along d: -1..1, or only 0 with a single cell.
  int reach_of(int d) const { return n[d] == 1 ? 0 : 1; }
};

/// The first pair (i, j) with the centre of one inside the other, searched over the
/// neighbouring cells of each particle, the Lees-Edwards images included: across the y
/// boundary the image row is displaced by the shift, so its x cells are looked up around
/// x - shift (image above) or x + shift (image below).
std::optional<std::pair<std::size_t, std::size_t>> coincident_pair(const Configuration& c) {
  const LeesEdwards le(c.box, c.strain);
  const double reach = *std::max_element(c.radius.begin(), c.radius.end());
  const Cells cells(c.box, reach, c.size());
  std::vector<Vec3> x = c.position;
  for (Vec3& p : x) le.wrap(p);
  std::vector<std::vector<std::size_t>> members(cells.count());
  for (std::size_t k = 0; k < x.size(); ++k)
    members[cells.id(cells.coord(x[k].x, 0), cells.coord(x[k].y, 1), cells.coord(x[k].z, 2))].push_back(k);
  // Rows above and below are always visited, even with a single row: their images carry the
  // shift, so they are other x cells (a repeated cell is merely checked twice).
  const int rx = cells.reach_of(0), ry = 1, rz = cells.reach_of(2);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int cy = cells.coord(x[i].y, 1), cz = cells.coord(x[i].z, 2);
    for (int row = cy - ry; row <= cy + ry; ++row) {
      const double shift = row >= cells.n[1] ? -le.shift() : row < 0 ? le.shift() : 0.0;
      const int cx = cells.coord(wrap_periodic(x[i].x + shift, c.box.lx), 0);
      for (int col = cx - rx; col <= cx + rx; ++col)
        for (int layer = cz - rz; layer <= cz + rz; ++layer)
          for (std::size_t j : members[cells.id(col, row, layer)]) {
            if (j == i) continue;
            const double d = norm(le.minimum_image(x[i], x[j]).r);
            if (d < std::max(c.radius[i], c.radius[j])) return std::make_pair(std::min(i, j), std::max(i, j));
          }
    }
  }
  return std::nullopt;
}

}  // namespace

std::string implausibility(const Configuration& c, const ParticleName& name) {
  if (c.size() == 0) return "no particles";
  if (c.position.size() != c.size()) return "positions and radii differ in number";
  if (std::string p = box_problem(c.box); !p.empty()) return p;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (std::string p = particle_problem(c, k, name); !p.empty()) return p;
  const double phi = c.volume_fraction();
  if (!(phi < 1.0))
    return "the box " + number(c.box.lx) + " x " + number(c.box.ly) + " x " + number(c.box.lz) +
           " cannot hold the particles (volume fraction " + number(phi) + " >= 1)";
  if (phi < kMinVolumeFraction)
    return "volume fraction " + number(phi) + " is below " + number(kMinVolumeFraction) +
           " (a box far too large for the particles)";
  if (const auto pair = coincident_pair(c))
    return name(pair->first) + " and " + name(pair->second) +
           " lie on top of each other (the centre of one is inside the other)";
  return {};
}

}  // namespace jamflow
