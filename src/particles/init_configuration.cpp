// Random overlap-free bidisperse configurations (docs/method.md section 10, with a different
// relaxation: LF_DEM runs its own dynamics with drag and dashpots; here the harmonic overlap
// energy is minimised with FIRE under a gradual compression, which reaches phi = 0.64).
#include "jamflow/particles/initial_configuration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamflow/geometry/lees_edwards.hpp"

namespace jamflow {
namespace {

constexpr double kPi = 3.14159265358979323846;

double sphere_volume(double a) { return 4.0 / 3.0 * kPi * a * a * a; }

/// Uniform double in [0, 1) from the top 53 bits of one 64-bit Mersenne Twister draw.
/// Written out because std::uniform_real_distribution is implementation-defined, and the
/// configuration must not depend on the standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

void validate(const InitSpec& s) {
  if (s.count < 2) {
    throw std::invalid_argument("InitSpec.count = " + std::to_string(s.count) + ": need at least 2 particles");
  }
  if (s.count > (std::size_t{1} << 31)) {
    throw std::invalid_argument("InitSpec.count = " + std::to_string(s.count) + ": at most 2^31 particles");
  }
  if (!(s.volume_fraction > 0.0 && s.volume_fraction <= kMaximumInitVolumeFraction)) {
    throw std::invalid_argument("InitSpec.volume_fraction = " + std::to_string(s.volume_fraction) +
                                ": allowed range (0, 0.64]");
  }
  if (!(std::isfinite(s.size_ratio) && s.size_ratio >= 1.0 && s.size_ratio <= 100.0)) {
    throw std::invalid_argument("InitSpec.size_ratio = " + std::to_string(s.size_ratio) + ": allowed range [1, 100]");
  }
  if (!(s.small_volume_share >= 0.0 && s.small_volume_share <= 1.0)) {
    throw std::invalid_argument("InitSpec.small_volume_share = " + std::to_string(s.small_volume_share) +
                                ": allowed range [0, 1]");
  }
  if (!finite_positive(s.box_aspect_y) || !finite_positive(s.box_aspect_z)) {
    throw std::invalid_argument("InitSpec.box_aspect_y/box_aspect_z = " + std::to_string(s.box_aspect_y) + "/" +
                                std::to_string(s.box_aspect_z) + ": must be finite and > 0");
  }
}

// ------------------------------------------------------------------------------------------
// Pair list for the relaxation: every pair (and periodic image) closer than its contact
// distance plus a skin. Along a box direction with at least 3 cells, a cell edge exceeds
// the list cut-off, so the minimum image is the only candidate; along a shorter direction
// (tiny boxes) all cells merge into one and every image within reach is listed explicitly.
// ------------------------------------------------------------------------------------------

struct ImagePair {
  std::uint32_t i, j;
  std::array<std::int8_t, 3> image;  ///< separation r = x_j + image * L - x_i
};

class PairList {
 public:
  PairList(const Box& box, const std::vector<double>& radius, double skin) : box_(box), radius_(radius), skin_(skin) {}

  /// Rebuild for radii scaled by `scale`; wraps the positions into the box first.
  void build(std::vector<Vec3>& x, double scale);
  /// True once some particle moved more than half the skin since the last build.
  bool stale(const std::vector<Vec3>& x) const;
  const std::vector<ImagePair>& pairs() const { return pairs_; }
  Vec3 image_shift(const ImagePair& p) const {
    return {p.image[0] * box_.lx, p.image[1] * box_.ly, p.image[2] * box_.lz};
  }

 private:
  Box box_;
  const std::vector<double>& radius_;
  double skin_;
  std::vector<ImagePair> pairs_;
  std::vector<Vec3> x_at_build_;
};

void PairList::build(std::vector<Vec3>& x, double scale) {
  const std::size_t n = x.size();
  for (Vec3& p : x) {
    for (int d = 0; d < 3; ++d) p[d] = wrap_periodic(p[d], box_.length(d));
  }
  x_at_build_ = x;
  const double a_max = *std::max_element(radius_.begin(), radius_.end());
  const double reach = 2.0 * a_max * scale + skin_;

  std::array<int, 3> cells{};
  std::array<int, 3> max_image{};  // explicit images along directions with a single cell
  for (int d = 0; d < 3; ++d) {
    const double L = box_.length(d);
    const int c = static_cast<int>(std::floor(L / reach));
    cells[d] = c >= 3 ? c : 1;
    max_image[d] = c >= 3 ? 0 : static_cast<int>(std::ceil(reach / L)) + 1;
  }
  auto cell_coord = [&](const Vec3& p, int d) {
    const int c = static_cast<int>(p[d] / box_.length(d) * cells[d]);
    return std::min(std::max(c, 0), cells[d] - 1);
  };
  auto cell_index = [&](int cx, int cy, int cz) { return (cz * cells[1] + cy) * cells[0] + cx; };

  // Counting sort of the particles into cells.
  const int n_cells = cells[0] * cells[1] * cells[2];
  std::vector<std::uint32_t> start(n_cells + 1, 0), members(n);
  std::vector<int> home(n);
  for (std::size_t k = 0; k < n; ++k) {
    home[k] = cell_index(cell_coord(x[k], 0), cell_coord(x[k], 1), cell_coord(x[k], 2));
    ++start[home[k] + 1];
  }
  for (int c = 0; c < n_cells; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) members[fill[home[k]]++] = static_cast<std::uint32_t>(k);
  }

  pairs_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<int, 3> ci{cell_coord(x[i], 0), cell_coord(x[i], 1), cell_coord(x[i], 2)};
    const int span_x = cells[0] >= 3 ? 1 : 0, span_y = cells[1] >= 3 ? 1 : 0, span_z = cells[2] >= 3 ? 1 : 0;
    for (int oz = -span_z; oz <= span_z; ++oz)
      for (int oy = -span_y; oy <= span_y; ++oy)
        for (int ox = -span_x; ox <= span_x; ++ox) {
          const int c = cell_index((ci[0] + ox + cells[0]) % cells[0], (ci[1] + oy + cells[1]) % cells[1],
                                   (ci[2] + oz + cells[2]) % cells[2]);
          for (std::uint32_t m = start[c]; m < start[c + 1]; ++m) {
            const std::uint32_t j = members[m];
            if (j <= i) continue;
            const double cut = scale * (radius_[i] + radius_[j]) + skin_;
            const Vec3 d = x[j] - x[i];
            // Candidate images per direction: the minimum image, or all within reach.
            std::array<int, 3> lo{}, hi{};
            for (int a = 0; a < 3; ++a) {
              if (max_image[a] == 0) {
                lo[a] = hi[a] = -static_cast<int>(std::lround(d[a] / box_.length(a)));
              } else {
                lo[a] = -max_image[a];
                hi[a] = max_image[a];
              }
            }
            for (int nz = lo[2]; nz <= hi[2]; ++nz)
              for (int ny = lo[1]; ny <= hi[1]; ++ny)
                for (int nx = lo[0]; nx <= hi[0]; ++nx) {
                  const Vec3 r{d.x + nx * box_.lx, d.y + ny * box_.ly, d.z + nz * box_.lz};
                  if (norm2(r) < cut * cut) {
                    pairs_.push_back(
                        {static_cast<std::uint32_t>(i),
                         j,
                         {static_cast<std::int8_t>(nx), static_cast<std::int8_t>(ny), static_cast<std::int8_t>(nz)}});
                  }
                }
          }
        }
  }
}

bool PairList::stale(const std::vector<Vec3>& x) const {
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (norm2(x[k] - x_at_build_[k]) > limit2) return true;
  }
  return false;
}

// ------------------------------------------------------------------------------------------
// FIRE minimisation (Bitzek et al., PRL 97, 170201 (2006)) of the harmonic overlap energy
// E = 1/2 sum_pairs max(0, s(a_i + a_j) - r)^2 at radii scaled by s, unit masses. It stops
// as soon as no pair overlaps: then every gap r - s(a_i + a_j) >= 0 holds exactly as tested.
// ------------------------------------------------------------------------------------------

struct FireParameters {
  double dt_initial = 0.05;
  double dt_max = 0.3;
  double max_step = 0.1;  ///< largest displacement of one particle in one step (units of a)
  int n_min = 5;
  double f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
};

class OverlapRelaxer {
 public:
  OverlapRelaxer(const Box& box, const std::vector<double>& radius) : radius_(radius), list_(box, radius, kSkin) {}

  /// Minimise the overlap energy at radii scale `scale` for at most `max_iterations` FIRE
  /// steps, stopping early once no pair overlaps. Returns the feasible scale of the result:
  /// the largest s' <= scale at which no pair overlaps (min over pairs of r / (a_i + a_j)).
  /// It equals `scale` on full success and is below it if the packing stayed jammed.
  double relax(std::vector<Vec3>& x, double scale, long max_iterations);

 private:
  static constexpr double kSkin = 0.3;
  /// Forces into f; returns the number of overlapping pairs.
  std::size_t overlap_forces(const std::vector<Vec3>& x, double scale, std::vector<Vec3>& f) const;
  /// min(scale, min over listed pairs of r / (a_i + a_j)); unlisted pairs are farther
  /// apart than scale (a_i + a_j) because the list is fresh.
  double feasible_scale(const std::vector<Vec3>& x, double scale) const;

  const std::vector<double>& radius_;
  PairList list_;
};

std::size_t OverlapRelaxer::overlap_forces(const std::vector<Vec3>& x, double scale, std::vector<Vec3>& f) const {
  std::fill(f.begin(), f.end(), Vec3{});
  std::size_t overlaps = 0;
  for (const ImagePair& p : list_.pairs()) {
    const Vec3 r = x[p.j] + list_.image_shift(p) - x[p.i];
    const double contact = scale * (radius_[p.i] + radius_[p.j]);
    const double r2 = norm2(r);
    if (r2 >= contact * contact) continue;
    ++overlaps;
    const double dist = std::sqrt(r2);
    // -dE/dx_j = (contact - r) r_hat; coincident centres get an arbitrary fixed direction.
    const Vec3 push = dist > 0.0 ? ((contact - dist) / dist) * r : Vec3{contact, 0.0, 0.0};
    f[p.j] += push;
    f[p.i] -= push;
  }
  return overlaps;
}

double OverlapRelaxer::feasible_scale(const std::vector<Vec3>& x, double scale) const {
  double ratio2 = scale * scale;
  for (const ImagePair& p : list_.pairs()) {
    const Vec3 r = x[p.j] + list_.image_shift(p) - x[p.i];
    const double sum = radius_[p.i] + radius_[p.j];
    ratio2 = std::min(ratio2, norm2(r) / (sum * sum));
  }
  return std::sqrt(ratio2);
}

double OverlapRelaxer::relax(std::vector<Vec3>& x, double scale, long max_iterations) {
  const FireParameters fp;
  const std::size_t n = x.size();
  std::vector<Vec3> v(n), f(n);
  double dt = fp.dt_initial, alpha = fp.alpha_start;
  int steps_since_uphill = 0;
  list_.build(x, scale);
  std::size_t overlaps = overlap_forces(x, scale, f);
  for (long it = 0; it < max_iterations; ++it) {
    if (overlaps == 0) return scale;
    double power = 0.0, v2 = 0.0, f2 = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      power += dot(f[k], v[k]);
      v2 += norm2(v[k]);
      f2 += norm2(f[k]);
    }
    if (f2 == 0.0) break;  // overlapping yet balanced: exactly jammed
    if (power > 0.0) {
      // Steer the velocity towards the force, and speed up after n_min downhill steps.
      const double mix = alpha * std::sqrt(v2 / f2);
      for (std::size_t k = 0; k < n; ++k) v[k] = (1.0 - alpha) * v[k] + mix * f[k];
      if (++steps_since_uphill > fp.n_min) {
        dt = std::min(dt * fp.f_inc, fp.dt_max);
        alpha *= fp.f_alpha;
      }
    } else {
      std::fill(v.begin(), v.end(), Vec3{});
      dt *= fp.f_dec;
      alpha = fp.alpha_start;
      steps_since_uphill = 0;
    }
    // Semi-implicit Euler step, with each displacement capped (large initial overlaps).
    for (std::size_t k = 0; k < n; ++k) {
      v[k] += dt * f[k];
      const double step = dt * norm(v[k]);
      if (step > fp.max_step) v[k] *= fp.max_step / step;
      x[k] += dt * v[k];
    }
    if (list_.stale(x)) list_.build(x, scale);
    overlaps = overlap_forces(x, scale, f);
  }
  return overlaps == 0 ? scale : feasible_scale(x, scale);
}

/// FIRE steps allowed per compression stage (deterministic: counted, never timed).
constexpr long kStageIterations = 5000;
/// Compression attempts before giving up.
constexpr int kMaxAttempts = 1000;
/// Random starts before giving up (only small systems near phi = 0.64 need more than one).
constexpr int kMaxStarts = 20;

/// Uniform random positions in conf.box, then the compression protocol up to radii
/// inflated by scale_goal. Returns the feasible scale reached (>= 1 + margin on success).
double compress_random_start(std::mt19937_64& rng, Configuration& conf, double scale_goal) {
  const double phi = conf.volume_fraction();
  conf.position.resize(conf.size());
  for (Vec3& p : conf.position) {
    p.x = uniform01(rng) * conf.box.lx;
    p.y = uniform01(rng) * conf.box.ly;
    p.z = uniform01(rng) * conf.box.lz;
  }

  // Compression protocol: relax at a moderate volume fraction, then repeatedly inflate the
  // radii a little beyond the current feasible scale and relax. Each attempt ends with a
  // feasible scale (largest overlap-free inflation of its result); an attempt is kept if it
  // raises it, otherwise the inflation step is halved (we are close to jamming).
  OverlapRelaxer relaxer(conf.box, conf.radius);
  const double phi_start = std::min(0.45, phi * std::pow(scale_goal, 3));
  double feasible = relaxer.relax(conf.position, std::cbrt(phi_start / phi), kStageIterations);
  double step = 0.01;  // relative radius inflation per attempt
  std::vector<Vec3> trial;
  for (int attempt = 0; attempt < kMaxAttempts && feasible < scale_goal && step > 1e-7; ++attempt) {
    const double target = std::min(scale_goal, feasible * (1.0 + step));
    trial = conf.position;
    const double reached = relaxer.relax(trial, target, kStageIterations);
    const bool slow = reached < feasible * (1.0 + 0.25 * step);
    if (reached > feasible) {
      conf.position.swap(trial);
      feasible = reached;
    }
    if (slow) step *= 0.5;
  }
  return feasible;
}

}  // namespace

SpeciesCounts bidisperse_counts(const InitSpec& spec) {
  validate(spec);
  // Method doc section 8: V = N / (phi1/v1 + phi2/v2), N1 = round(phi1 V / v1).
  const double phi1 = spec.volume_fraction * spec.small_volume_share;
  const double phi2 = spec.volume_fraction - phi1;
  const double v1 = sphere_volume(1.0), v2 = sphere_volume(spec.size_ratio);
  const double volume = static_cast<double>(spec.count) / (phi1 / v1 + phi2 / v2);
  const double n1 = std::round(phi1 * volume / v1);
  SpeciesCounts c;
  c.small = std::min(spec.count, static_cast<std::size_t>(n1));
  c.large = spec.count - c.small;
  return c;
}

Configuration generate_configuration(const InitSpec& spec) {
  const SpeciesCounts counts = bidisperse_counts(spec);  // validates spec
  Configuration conf;
  conf.radius.assign(counts.small, 1.0);
  conf.radius.resize(spec.count, spec.size_ratio);

  // Box from the particle volume: Lx^3 * aspect_y * aspect_z = sum(v) / phi (section 8).
  const double particle_volume = counts.small * sphere_volume(1.0) + counts.large * sphere_volume(spec.size_ratio);
  const double lx = std::cbrt(particle_volume / (spec.volume_fraction * spec.box_aspect_y * spec.box_aspect_z));
  conf.box = Box{lx, lx * spec.box_aspect_y, lx * spec.box_aspect_z};
  conf.strain = 0.0;

  const double a_max = counts.large > 0 ? spec.size_ratio : 1.0;
  // Gaps after deflating from scale s are >= (s - 1)(a_i + a_j) >= 2(s - 1).
  const double scale_min = 1.0 + 0.5 * kMinimumSurfaceGap * 1.001;
  // A particle must not touch its own periodic image.
  const double scale_box = conf.box.min_length() / (2.0 * a_max) * (1.0 - 1e-9);
  if (scale_box < scale_min) {
    throw std::invalid_argument("InitSpec: box edge " + std::to_string(conf.box.min_length()) +
                                " is below the largest diameter plus the gap margin; raise count or lower "
                                "volume_fraction or the box aspect ratios");
  }
  // Aim at radii inflated by 1% (gaps >= 0.02 a, as LF_DEM's x1.01), but keep the inflated
  // volume fraction <= 0.642, safely below jamming (phi_J ~ 0.648 for 1:1.4 spheres).
  const double scale_goal = std::min({1.01, std::max(scale_min, std::cbrt(0.642 / spec.volume_fraction)), scale_box});

  // Near phi = 0.64 a small system can jam below the target (phi_J fluctuates from one
  // random start to the next); then start again from new random positions drawn from the
  // same generator, so the result still depends on the seed alone.
  std::mt19937_64 rng(spec.seed);
  double phi_jammed = 0.0;
  for (int start = 0; start < kMaxStarts; ++start) {
    const double feasible = compress_random_start(rng, conf, scale_goal);
    if (feasible >= scale_min) {
      for (Vec3& p : conf.position) {
        for (int d = 0; d < 3; ++d) p[d] = wrap_periodic(p[d], conf.box.length(d));
      }
      return conf;
    }
    phi_jammed = std::max(phi_jammed, spec.volume_fraction * std::pow(feasible, 3));
  }
  throw std::runtime_error("generate_configuration: jammed at volume fraction " + std::to_string(phi_jammed) +
                           " (best of " + std::to_string(kMaxStarts) + " random starts) before reaching " +
                           std::to_string(spec.volume_fraction) + " without overlaps; try another seed");
}

}  // namespace jamflow
