// jamflow_predict_decomposition: how good is the column decomposition for N particles on
// P ranks? Runs the real partitioner (parallel::partition_columns on the ColumnGrid that
// dynamics::Domain builds: target column width 2.0) for P = 1, 2, 4, ..., p_max, without MPI
// and without the physics, and writes a CSV and a markdown report (bench/results/).
//
// Positions: generate_configuration (the engine's initial state) for N <= --generated-max
// (default 200000: every default N), uniformly random positions in the same box above it (the box of a bidisperse
// 1:1.4, equal-volume mix at the requested phi, method doc section 8).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "decomposition_predictor.hpp"
#include "jamflow/particles/initial_configuration.hpp"

namespace {
using namespace jamflow;

struct Options {
  std::vector<std::size_t> counts{2000, 8000, 32000, 128000};
  double phi = 0.56;
  double halo = 3.9;  // 3.5 (max lubrication range of a 1.4-1.4 pair) + 0.4 skin
  double column_width = 2.0;
  int p_max = 1024;
  std::size_t generated_max = 200000;
  std::uint64_t seed = 1;
  std::string csv, markdown;
};

struct Sample {
  std::size_t n = 0;
  Box box;
  std::string source;  // "generate_configuration" or "uniform random"
  std::vector<Vec3> positions;
};

double sphere_volume(double a) { return 4.0 / 3.0 * M_PI * a * a * a; }

Sample make_sample(std::size_t n, const Options& opt) {
  InitSpec spec;
  spec.count = n;
  spec.volume_fraction = opt.phi;
  spec.seed = opt.seed;
  Sample s;
  s.n = n;
  if (n <= opt.generated_max) {
    Configuration c = generate_configuration(spec);
    s.box = c.box;
    s.positions = std::move(c.position);
    s.source = "generate_configuration";
    return s;
  }
  // The box generate_configuration would use: L^3 = sum of particle volumes / phi (section 8).
  const SpeciesCounts k = bidisperse_counts(spec);
  const double lx = std::cbrt((k.small * sphere_volume(1.0) + k.large * sphere_volume(spec.size_ratio)) / opt.phi);
  s.box = Box{lx, lx, lx};
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> ux(0.0, lx);
  s.positions.resize(n);
  for (Vec3& x : s.positions) x = Vec3{ux(rng), ux(rng), ux(rng)};
  s.source = "uniform random";
  return s;
}

struct Row {
  std::size_t n;
  double box_length;
  std::string source;
  bench::DecompositionQuality q;
  double cubic_ratio, square_ratio;
};

std::vector<Row> predict(const Sample& s, const Options& opt) {
  const parallel::ColumnGrid grid = parallel::ColumnGrid::for_box(s.box, opt.column_width);
  // Column weights exactly as Domain::distribute passes them to the partitioner.
  std::vector<int> counts(grid.count(), 0);
  for (const Vec3& x : s.positions) ++counts[grid.column_of(x)];
  std::vector<Row> rows;
  for (int p = 1; p <= opt.p_max; p *= 2) {
    const std::vector<int> owners = parallel::partition_columns(grid, counts, p);
    const auto stats = bench::part_statistics(grid, owners, p, s.positions, opt.halo);
    rows.push_back({s.n, s.box.ly, s.source, bench::summarize(stats, s.n, grid.count()),
                    bench::cubic_halo_ratio(s.box.lx, p, opt.halo),
                    bench::square_column_halo_ratio(s.box.ly, p, opt.halo)});
  }
  return rows;
}

void write_csv(const std::string& path, const std::vector<Row>& rows, const Options& opt) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("--csv: cannot open " + path);
  f << "N,phi,box_length,positions,halo_width,columns,P,empty_parts,owned_mean,owned_max,imbalance,"
       "ghosts_mean,ghosts_max,ghost_ratio,ghost_ratio_max,work_imbalance,partners_mean,partners_max,"
       "columns_min,columns_max,parts_seeing_all,cubic_ratio,square_column_ratio\n";
  for (const Row& r : rows) {
    const auto& q = r.q;
    f << fmt::format(
        "{},{},{:.4f},{},{},{},{},{},{:.2f},{},{:.4f},{:.2f},{},{:.4f},{:.4f},{:.4f},{:.2f},{},{},{},{},{:.4f},{:.4f}"
        "\n",
        r.n, opt.phi, r.box_length, r.source, opt.halo, q.columns, q.parts, q.empty_parts, q.owned_mean, q.owned_max,
        q.imbalance, q.ghosts_mean, q.ghosts_max, q.ghost_ratio, q.ghost_ratio_max, q.work_imbalance, q.partners_mean,
        q.partners_max, q.columns_min, q.columns_max, q.parts_seeing_all, r.cubic_ratio, r.square_ratio);
  }
}

/// First part count at which `bad` holds, or 0 when it never does in the scan.
template <class Pred>
int first_p(const std::vector<Row>& rows, std::size_t n, Pred bad) {
  for (const Row& r : rows)
    if (r.n == n && bad(r)) return r.q.parts;
  return 0;
}

std::string p_or_never(int p, int p_max) { return p ? std::to_string(p) : fmt::format("> {}", p_max); }

/// Last P of an unbroken run from P = 1 for which `good` holds.
template <class Pred>
int last_good_p(const std::vector<Row>& rows, std::size_t n, Pred good) {
  int last = 0;
  for (const Row& r : rows) {
    if (r.n != n) continue;
    if (!good(r)) break;
    last = r.q.parts;
  }
  return last;
}

/// The data-driven reading of the tables: one paragraph per N plus the analytic crossovers.
void write_reading(std::ofstream& f, const std::vector<Row>& rows, const std::vector<Sample>& samples,
                   const Options& opt) {
  const double h = opt.halo;
  // Ideal halos exceed the owned volume when ((s+2h)/s)^2 > 2, i.e. s < 2h/(sqrt2 - 1), and
  // ((l+2h)/l)^3 > 2, i.e. l < 2h/(cbrt2 - 1).
  const double s_star = 2.0 * h / (std::sqrt(2.0) - 1.0), l_star = 2.0 * h / (std::cbrt(2.0) - 1.0);
  f << "## Reading\n\n"
    << fmt::format(
           "The halo is h = {} deep, about two column widths, on every side of a part in y and z "
           "(columns span x, so there is no halo in x). Even ideal square columns then carry more "
           "ghosts than owned particles once their side s < 2h/(sqrt2 - 1) = {:.1f}, i.e. P > (L/{:.1f})^2; "
           "ideal cubes only once l < 2h/(cbrt2 - 1) = {:.1f}, i.e. P > (L/{:.1f})^3. Columns have the "
           "smaller halo at small P (a 2-D surface instead of 3-D) and the larger one at large P.\n\n",
           h, s_star, s_star, l_star, l_star);
  for (const Sample& s : samples) {
    int columns = 0;
    for (const Row& r : rows)
      if (r.n == s.n) columns = r.q.columns;
    const int balanced = last_good_p(rows, s.n, [](const Row& r) { return r.q.imbalance <= 1.10; });
    const int cheap = last_good_p(rows, s.n, [](const Row& r) { return r.q.ghost_ratio <= 1.0; });
    const int cubic_cheap = last_good_p(rows, s.n, [](const Row& r) { return r.cubic_ratio <= 1.0; });
    const int empty = first_p(rows, s.n, [](const Row& r) { return r.q.empty_parts > 0; });
    f << fmt::format(
        "- **N = {}** (L = {:.1f}, {} columns, {:.1f} particles per column): owned counts balanced "
        "within 10% up to P = {} ({:.0f} particles per rank); ghosts stay below the owned count up to "
        "P = {} (ideal cubes: up to P = {}).",
        s.n, s.box.lx, columns, static_cast<double>(s.n) / columns, balanced,
        static_cast<double>(s.n) / std::max(1, balanced), cheap, cubic_cheap);
    if (empty)
      f << fmt::format(
          " From P = {} there are more ranks than columns ({}) and ranks sit empty: the "
          "decomposition cannot use them at all.",
          empty, columns);
    else
      f << fmt::format(" No rank is empty up to P = {} ({} columns).", opt.p_max, columns);
    f << "\n";
  }
  f << "\nRule of thumb for a cluster run: the column decomposition stops scaling when a part is narrower "
       "than its halo, i.e. when ghosts exceed owned particles: from there on a rank spends more of its "
       "neighbour search, pair list and halo traffic on copies than on its own particles, so the parallel "
       "efficiency of those phases falls quickly. It stops working when P exceeds the number of "
       "columns floor(L/2)^2, where ranks get no particles at all. Load balance itself is not the limit: "
       "METIS keeps it within a few percent until a part has only a handful of columns. Beyond these rank "
       "counts a 3-D (x-split) decomposition would be needed, which the Lees-Edwards shift makes harder "
       "(why columns: include/jamflow/parallel/decomposition.hpp).\n";
}

void write_markdown(const std::string& path, const std::vector<Row>& rows, const std::vector<Sample>& samples,
                    const Options& opt, double seconds) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("--md: cannot open " + path);
  f << "# Column decomposition: predicted quality vs rank count\n\n"
    << "Generated by `jamflow_predict_decomposition` (bench/predict_decomposition.cpp); plot: "
       "`bench/plot_decomposition.py` -> `decomposition_prediction.png`. Do not edit by hand: rerun.\n\n"
    << fmt::format(
           "Setup: phi = {}, bidisperse 1:1.4 equal volume fractions, halo width h = {} "
           "(3.5 max lubrication range of a 1.4-1.4 pair + 0.4 skin = the Verlet list range "
           "Domain uses for ghosts), columns from `ColumnGrid::for_box(box, {})`, owners from "
           "`parallel::partition_columns` (METIS k-way on the periodic column graph, vertex "
           "weight = particles + 1, exactly as `Domain::distribute`), ghosts by the square rule "
           "of `ColumnDecomposition::ranks_near`. Partners = parts sent to or received from "
           "(as `HaloPlan::partners`). Whole scan took {:.1f} s.\n\n",
           opt.phi, opt.halo, opt.column_width, seconds);
  f << "Reference ratios: `cubic` = ideal 3-D cubes ((l+2h)^3 - l^3)/l^3, l = L/P^(1/3); "
       "`square col` = ideal square x-columns ((s+2h)^2 - s^2)/s^2, s = L/P^(1/2) (both capped at "
       "P-1, the halo cannot exceed the rest of the box). `ghost/owned` = total ghosts / total owned "
       "(= mean ghosts / mean owned); `work imb` = max/mean of owned + ghosts (the pair-list and "
       "neighbour-search load).\n\n";
  for (const Sample& s : samples) {
    int columns = 0;
    for (const Row& r : rows)
      if (r.n == s.n) columns = r.q.columns;
    f << fmt::format("## N = {} (L = {:.2f}, {} columns = {}^2ish, positions: {})\n\n", s.n, s.box.lx, columns,
                     static_cast<int>(std::lround(std::sqrt(columns))), s.source);
    f << "| P | cols/part min-max | empty | owned mean | imbalance | ghosts mean | ghosts max | ghost/owned "
         "| max ghost/owned | work imb | partners mean/max | cubic | square col |\n"
      << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const Row& r : rows) {
      if (r.n != s.n) continue;
      const auto& q = r.q;
      f << fmt::format(
          "| {} | {}-{} | {} | {:.1f} | {:.3f} | {:.1f} | {} | {:.2f} | {:.2f} | {:.3f} | {:.1f}/{} | "
          "{:.2f} | {:.2f} |\n",
          q.parts, q.columns_min, q.columns_max, q.empty_parts, q.owned_mean, q.imbalance, q.ghosts_mean, q.ghosts_max,
          q.ghost_ratio, q.ghost_ratio_max, q.work_imbalance, q.partners_mean, q.partners_max, r.cubic_ratio,
          r.square_ratio);
    }
    f << "\n";
  }
  f << "## Where the column design stops scaling (computed from the tables above)\n\n"
    << "| N | columns | imbalance > 1.10 from P | ghosts > owned from P | ghosts > 3x owned from P | a part "
       "sees every particle from P | empty parts from P |\n|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Sample& s : samples) {
    int columns = 0;
    for (const Row& r : rows)
      if (r.n == s.n) columns = r.q.columns;
    f << fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", s.n, columns,
                     p_or_never(first_p(rows, s.n, [](const Row& r) { return r.q.imbalance > 1.10; }), opt.p_max),
                     p_or_never(first_p(rows, s.n, [](const Row& r) { return r.q.ghost_ratio > 1.0; }), opt.p_max),
                     p_or_never(first_p(rows, s.n, [](const Row& r) { return r.q.ghost_ratio > 3.0; }), opt.p_max),
                     p_or_never(first_p(rows, s.n, [](const Row& r) { return r.q.parts_seeing_all > 0; }), opt.p_max),
                     p_or_never(first_p(rows, s.n, [](const Row& r) { return r.q.empty_parts > 0; }), opt.p_max));
  }
  f << "\n";
  write_reading(f, rows, samples, opt);
}

std::vector<std::size_t> check(const Options& opt) {
  if (!(opt.phi > 0.0 && opt.phi <= kMaximumInitVolumeFraction))
    throw std::invalid_argument("--phi must be in (0, 0.64]");
  if (!(opt.halo > 0.0)) throw std::invalid_argument("--halo must be > 0");
  if (!(opt.column_width > 0.0)) throw std::invalid_argument("--column-width must be > 0");
  if (opt.p_max < 1 || opt.p_max > 65536) throw std::invalid_argument("--p-max must be in [1, 65536]");
  for (std::size_t n : opt.counts)
    if (n < 2) throw std::invalid_argument("--n: every count must be >= 2");
  return opt.counts;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"Predict the column decomposition quality (imbalance, ghosts, partners) vs rank count"};
  app.add_option("--n", opt.counts, "particle counts")->delimiter(',');
  app.add_option("--phi", opt.phi, "volume fraction (0, 0.64]");
  app.add_option("--halo", opt.halo, "halo width = Verlet list range (max pair range + skin)");
  app.add_option("--column-width", opt.column_width, "target column width (Domain uses 2.0)");
  app.add_option("--p-max", opt.p_max, "largest part count (P = 1, 2, 4, ... up to it)");
  app.add_option("--generated-max", opt.generated_max,
                 "largest N that uses generate_configuration; above: uniform random positions");
  app.add_option("--seed", opt.seed, "seed of the positions");
  app.add_option("--csv", opt.csv, "CSV output path")->required();
  app.add_option("--md", opt.markdown, "markdown report path (optional)");
  CLI11_PARSE(app, argc, argv);
  try {
    check(opt);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Sample> samples;
    std::vector<Row> rows;
    for (std::size_t n : opt.counts) {
      samples.push_back(make_sample(n, opt));
      samples.back().positions.shrink_to_fit();
      for (Row& r : predict(samples.back(), opt)) {
        std::cout << fmt::format("N={:7d} P={:5d} imbalance={:.3f} ghost/owned={:.3f} partners max={} empty={}\n", r.n,
                                 r.q.parts, r.q.imbalance, r.q.ghost_ratio, r.q.partners_max, r.q.empty_parts);
        rows.push_back(std::move(r));
      }
      samples.back().positions.clear();  // keep only the metadata
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_csv(opt.csv, rows, opt);
    if (!opt.markdown.empty()) write_markdown(opt.markdown, rows, samples, opt, seconds);
  } catch (const std::exception& e) {
    std::cerr << "jamflow_predict_decomposition: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
