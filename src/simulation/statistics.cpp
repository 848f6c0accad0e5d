#include "jamflow/simulation/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <stdexcept>

#include "jamflow/input_error.hpp"
#include "jamflow/simulation/autocorrelation.hpp"

namespace jamflow::simulation {

namespace {
// The columns before and after the contributions' eta_<name>.
const std::vector<std::string> kLeading = {"strain", "time", "rate", "stress", "eta_r"};
const std::vector<std::string> kTrailing = {
    "N1",      "N2",          "pressure", "contacts_per_particle", "frictional_fraction",
    "min_gap", "max_overlap", "dt",       "cg_iterations",         "kn"};
}  // namespace

std::vector<std::string> rheology_header(const std::vector<std::string>& contributions) {
  std::vector<std::string> h = kLeading;
  for (const auto& c : contributions) h.push_back("eta_" + c);
  h.insert(h.end(), kTrailing.begin(), kTrailing.end());
  return h;
}

std::vector<std::string> contributions_of_header(const std::vector<std::string>& header) {
  const std::size_t fixed = kLeading.size() + kTrailing.size();
  if (header.size() < fixed) throw std::invalid_argument("not a rheology header: too few columns");
  std::vector<std::string> names;
  for (std::size_t k = kLeading.size(); k < header.size() - kTrailing.size(); ++k) {
    if (header[k].rfind("eta_", 0) != 0)
      throw std::invalid_argument("not a rheology header: column '" + header[k] + "'");
    names.push_back(header[k].substr(4));
  }
  if (rheology_header(names) != header) throw std::invalid_argument("not a rheology header");
  return names;
}

std::vector<double> to_values(const RheologyRow& r) {
  std::vector<double> v = {r.strain, r.time, r.rate, r.stress, r.eta_r};
  v.insert(v.end(), r.eta_parts.begin(), r.eta_parts.end());
  for (double x : {r.N1, r.N2, r.pressure, r.contacts_per_particle, r.frictional_fraction, r.min_gap, r.max_overlap,
                   r.dt, r.cg_iterations, r.kn})
    v.push_back(x);
  return v;
}

RheologyRow from_values(const std::vector<double>& v, std::size_t n_parts) {
  if (v.size() != kLeading.size() + n_parts + kTrailing.size())
    throw std::invalid_argument("rheology row: wrong number of columns");
  RheologyRow r;
  double* lead[] = {&r.strain, &r.time, &r.rate, &r.stress, &r.eta_r};
  double* trail[] = {&r.N1,      &r.N2,          &r.pressure, &r.contacts_per_particle, &r.frictional_fraction,
                     &r.min_gap, &r.max_overlap, &r.dt,       &r.cg_iterations,         &r.kn};
  std::size_t k = 0;
  for (double* f : lead) *f = v[k++];
  r.eta_parts.assign(v.begin() + static_cast<std::ptrdiff_t>(k), v.begin() + static_cast<std::ptrdiff_t>(k + n_parts));
  k += n_parts;
  for (double* f : trail) *f = v[k++];
  return r;
}

RheologyRow from_cells(const std::vector<std::string>& cells, std::size_t n_parts) {
  std::vector<double> v;
  for (const auto& c : cells) {
    char* end = nullptr;
    v.push_back(std::strtod(c.c_str(), &end));
    // strtod, not stod: a damaged cell is one clear message, not std::stod's bare "stod".
    if (c.empty() || end != c.c_str() + c.size()) throw std::invalid_argument("'" + c + "' is not a number");
  }
  return from_values(v, n_parts);
}

std::vector<RheologyRow> rheology_rows(const io::AtomicCsvTable& table) {
  std::vector<RheologyRow> rows;
  std::size_t n_parts = 0;
  try {
    n_parts = contributions_of_header(table.header()).size();
  } catch (const std::invalid_argument& e) {
    throw InputError("table '" + table.path() + "': " + e.what());
  }
  for (std::size_t k = 0; k < table.n_rows(); ++k) {
    try {
      rows.push_back(from_cells(table.row(k), n_parts));
    } catch (const std::invalid_argument& e) {
      throw InputError("table '" + table.path() + "': row " + std::to_string(k + 1) + ": " + e.what());
    }
  }
  return rows;
}

namespace {
Estimate mean_and_error(const std::vector<double>& x) {
  Estimate e;
  if (x.empty()) return e;
  for (double v : x) e.mean += v;
  e.mean /= x.size();
  if (x.size() < 2) return e;
  double var = 0.0;
  for (double v : x) var += (v - e.mean) * (v - e.mean);
  var /= (x.size() - 1);
  e.stderr = std::sqrt(var / x.size());
  return e;
}
}  // namespace

namespace {
/// In stress control eta_r = sigma <dt/dstrain> over the rows [first, end), so its relative
/// error is that of the mean time per strain of the row intervals (docs/flow-states.md,
/// "Correlated errors"). Intervals without strain (an arrested run) are skipped.
void add_correlated_error(const std::vector<RheologyRow>& rows, std::size_t first, SteadyState& ss) {
  std::vector<double> time_per_strain, spacing;
  for (std::size_t k = first; k < rows.size(); ++k) {
    const double d_strain = rows[k].strain - rows[k - 1].strain;
    if (!(std::abs(d_strain) > 0.0)) continue;
    time_per_strain.push_back((rows[k].time - rows[k - 1].time) / std::abs(d_strain));
    spacing.push_back(std::abs(d_strain));
  }
  if (time_per_strain.size() < 4) return;
  const CorrelatedMean c = correlated_mean(time_per_strain);
  if (c.mean > 0.0) ss.eta_r_stderr_correlated = std::abs(ss.eta_r.mean) * c.stderr / c.mean;
  std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
  ss.decorrelation_strain = 2.0 * c.tau_int * spacing[spacing.size() / 2];
}
}  // namespace

SteadyState steady_state(const std::vector<RheologyRow>& rows, double transient, int blocks) {
  SteadyState ss;
  if (rows.size() < 2) return ss;
  const double s0 = rows.front().strain, s1 = rows.back().strain;
  const double cut = s0 + transient * (s1 - s0);
  std::size_t first = 1;  // row 0 is the start configuration; block k uses row differences
  while (first < rows.size() && rows[first].strain <= cut + 1e-12) ++first;
  const std::size_t n = rows.size() - first;
  if (n == 0) return ss;
  int nb = std::max(1, std::min<int>(blocks, static_cast<int>(n / 2)));
  ss.rows_used = static_cast<int>(n);
  ss.blocks = nb;
  ss.strain_from = rows[first - 1].strain;
  ss.strain_to = s1;
  const std::size_t n_parts = rows.front().eta_parts.size();
  std::vector<double> rate, eta, n1, n2, p, z, f, ov;
  std::vector<std::vector<double>> parts(n_parts);
  for (int b = 0; b < nb; ++b) {
    const std::size_t lo = first + n * b / nb, hi = first + n * (b + 1) / nb;  // rows [lo, hi)
    const double d_strain = rows[hi - 1].strain - rows[lo - 1].strain;
    const double d_time = rows[hi - 1].time - rows[lo - 1].time;
    const double r = d_time > 0 ? d_strain / d_time : rows[hi - 1].rate;
    auto mean_of = [&](const std::function<double(const RheologyRow&)>& g) {
      double acc = 0.0;
      for (std::size_t k = lo; k < hi; ++k) acc += g(rows[k]);
      return acc / static_cast<double>(hi - lo);
    };
    rate.push_back(r);
    const double sigma = mean_of([](const RheologyRow& q) { return q.stress; });
    eta.push_back(sigma / r);
    for (std::size_t c = 0; c < n_parts; ++c)
      parts[c].push_back(mean_of([c](const RheologyRow& q) { return q.eta_parts.at(c) * q.rate; }) / r);
    n1.push_back(mean_of([](const RheologyRow& q) { return q.N1; }));
    n2.push_back(mean_of([](const RheologyRow& q) { return q.N2; }));
    p.push_back(mean_of([](const RheologyRow& q) { return q.pressure; }));
    z.push_back(mean_of([](const RheologyRow& q) { return q.contacts_per_particle; }));
    f.push_back(mean_of([](const RheologyRow& q) { return q.frictional_fraction; }));
    ov.push_back(mean_of([](const RheologyRow& q) { return q.max_overlap; }));
  }
  ss.rate = mean_and_error(rate);
  ss.eta_r = mean_and_error(eta);
  ss.N1 = mean_and_error(n1);
  ss.N2 = mean_and_error(n2);
  ss.pressure = mean_and_error(p);
  for (const auto& x : parts) ss.eta_parts.push_back(mean_and_error(x));
  ss.contacts_per_particle = mean_and_error(z);
  ss.frictional_fraction = mean_and_error(f);
  ss.max_overlap = mean_and_error(ov);
  add_correlated_error(rows, first, ss);
  return ss;
}

bool target_error_reached(const std::vector<RheologyRow>& rows, const TargetError& t) {
  if (!(t.relative_error > 0.0) || rows.size() < 2) return false;
  if (rows.back().strain - rows.front().strain < t.min_strain) return false;
  const SteadyState ss = steady_state(rows, t.transient, t.blocks);
  if (ss.blocks < t.blocks || !(ss.eta_r.mean > 0.0)) return false;
  return std::max(ss.eta_r.stderr, ss.eta_r_stderr_correlated) <= t.relative_error * ss.eta_r.mean;
}

}  // namespace jamflow::simulation
