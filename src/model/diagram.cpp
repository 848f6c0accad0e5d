#include "jamflow/model/diagram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace jamflow::model {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> grid(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    grid[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
  }
  return grid;
}

bool flows(const FlowModel& model, double phi, double sigma_hat) {
  return std::isfinite(model.viscosity(phi, sigma_hat));
}

// Bisection in ln sigma for g(sigma) = 0 with g(lo), g(hi) of opposite sign.
template <class G>
double bisect_log(G g, double lo, double hi) {
  double g_lo = g(lo);
  for (int it = 0; it < 200 && hi / lo > 1.0 + 1e-13; ++it) {
    const double mid = std::sqrt(lo * hi);
    const double g_mid = g(mid);
    if ((g_mid > 0.0) == (g_lo > 0.0)) {
      lo = mid;
      g_lo = g_mid;
    } else {
      hi = mid;
    }
  }
  return std::sqrt(lo * hi);
}

}  // namespace

void DiagramOptions::validate() const {
  if (!(phi_min > 0.0 && phi_min < 1.0)) {
    throw std::invalid_argument(fmt::format("phi_min = {} must be in (0, 1)", phi_min));
  }
  if (phi_points < 2 || sigma_points < 3) {
    throw std::invalid_argument("phi_points must be >= 2 and sigma_points >= 3");
  }
  if (!(sigma_hat_min > 0.0 && sigma_hat_max > sigma_hat_min)) {
    throw std::invalid_argument(
        fmt::format("sigma_hat range [{}, {}] must satisfy 0 < min < max", sigma_hat_min, sigma_hat_max));
  }
  if (!(flat_tolerance > 0.0 && dst_slope > flat_tolerance)) {
    throw std::invalid_argument("need 0 < flat_tolerance < dst_slope");
  }
}

std::vector<double> dst_stresses(const FlowModel& model, double phi, const DiagramOptions& options) {
  // d rate/d sigma = (1 - d ln eta/d ln sigma)/eta vanishes where the log slope crosses 1.
  auto g = [&](double s) { return model.log_slope(phi, s) - 1.0; };
  std::vector<double> roots;
  const std::vector<double> grid = log_grid(options.sigma_hat_min, options.sigma_hat_max, options.sigma_points);
  for (std::size_t i = 1; i < grid.size(); ++i) {
    if (!flows(model, phi, grid[i - 1]) || !flows(model, phi, grid[i])) continue;
    const double g0 = g(grid[i - 1]), g1 = g(grid[i]);
    if (g0 == 0.0)
      roots.push_back(grid[i - 1]);
    else if ((g0 < 0.0) != (g1 < 0.0))
      roots.push_back(bisect_log(g, grid[i - 1], grid[i]));
  }
  return roots;
}

double max_log_slope(const FlowModel& model, double phi, const DiagramOptions& options) {
  double best = -kInf;
  for (double s : log_grid(options.sigma_hat_min, options.sigma_hat_max, options.sigma_points)) {
    if (flows(model, phi, s)) best = std::max(best, model.log_slope(phi, s));
  }
  return best;
}

double shear_jamming_stress(const FrictionalModel& frictional, double phi, const DiagramOptions& options) {
  const double lo = options.sigma_hat_min, hi = options.sigma_hat_max;
  auto g = [&](double s) { return frictional.phi_m(s) - phi; };
  if ((g(lo) > 0.0) == (g(hi) > 0.0)) return kNaN;
  return bisect_log(g, lo, hi);
}

StateDiagram compute_state_diagram(const AttractionModel& model, const DiagramOptions& options) {
  options.validate();
  const FrictionalModel& fr = model.frictional;
  StateDiagram d;
  d.F_A = model.F_A;
  d.phi_J0 = fr.phi_J0;
  d.phi_Jmu = fr.phi_Jmu;
  const bool divergent = model.has_hb && model.sigma_y.form == PhiInterpolation::divergence;
  d.phi_y_m = divergent ? model.sigma_y.phi_div.value : kNaN;
  const double phi_top = options.phi_max > 0.0 ? options.phi_max : fr.phi_J0;
  const double sigma_cap = options.sigma_hat_max;

  auto yield_stress = [&](double phi) { return model.has_hb ? model.sigma_y.value(phi) : 0.0; };
  // The flowing window at phi is (sigma_y, sigma_sj); it is open while sigma_y < sigma_sj.
  auto window_open = [&](double phi) {
    if (phi >= fr.phi_J0) return false;
    const double sy = yield_stress(phi);
    if (!std::isfinite(sy)) return false;
    const double sj = phi > fr.phi_Jmu ? shear_jamming_stress(fr, phi, options) : sigma_cap;
    return std::isnan(sj) ? sy < sigma_cap : sy < sj;
  };

  for (int i = 0; i < options.phi_points; ++i) {
    const double phi = options.phi_min + (phi_top - options.phi_min) * i / (options.phi_points - 1);
    const double sy = yield_stress(phi);
    if (model.has_hb && std::isfinite(sy) && sy < sigma_cap) d.yield_line.emplace_back(phi, sy);
    if (phi > fr.phi_Jmu && phi < fr.phi_J0) {
      const double sj = shear_jamming_stress(fr, phi, options);
      if (std::isfinite(sj)) d.shear_jamming_line.emplace_back(phi, sj);
    }
    const std::vector<double> roots = dst_stresses(model.at(phi), phi, options);
    if (!roots.empty()) {
      d.dst_line.push_back({phi, roots.front(), roots.size() > 1 ? roots[1] : kNaN});
    }
  }
  for (double s : log_grid(options.sigma_hat_min, options.sigma_hat_max, options.sigma_points)) {
    d.jamming_line.emplace_back(s, fr.phi_m(s));
  }

  // phi_flow_max: bisection on the window being open, from the last open grid phi.
  double open = kNaN, closed = kNaN;
  for (int i = 0; i < options.phi_points; ++i) {
    const double phi = options.phi_min + (fr.phi_J0 - options.phi_min) * i / (options.phi_points - 1);
    if (window_open(phi))
      open = phi;
    else if (std::isfinite(open)) {
      closed = phi;
      break;
    }
  }
  if (std::isfinite(open) && std::isfinite(closed)) {
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (open + closed);
      (window_open(mid) ? open : closed) = mid;
    }
  }
  d.phi_flow_max = open;

  // phi_C: smallest phi where max_sigma d ln eta/d ln sigma reaches 1 (a DST root exists).
  auto has_dst = [&](double phi) { return max_log_slope(model.at(phi), phi, options) >= 1.0; };
  d.phi_C = kNaN;
  double below = options.phi_min;
  if (!has_dst(below)) {
    const double top = std::isfinite(d.phi_flow_max) ? d.phi_flow_max : fr.phi_J0;
    for (int i = 1; i < options.phi_points; ++i) {
      const double phi = options.phi_min + (top - options.phi_min) * i / (options.phi_points - 1);
      if (has_dst(phi)) {
        double above = phi;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (below + above);
          (has_dst(mid) ? above : below) = mid;
        }
        d.phi_C = above;
        break;
      }
      below = phi;
    }
  } else {
    d.phi_C = options.phi_min;  // DST already at the lower edge of the requested range
  }
  return d;
}

std::vector<ClassifiedPoint> classify_points(const std::vector<FlowPoint>& points, double phi_Jmu,
                                             const DiagramOptions& options) {
  std::vector<ClassifiedPoint> out;
  for (const FlowCurve& curve : group_flow_curves(points)) {
    std::vector<std::size_t> flowing;
    for (std::size_t i = 0; i < curve.points.size(); ++i) {
      if (curve.points[i].flowing() && curve.points[i].eta_r > 0.0) flowing.push_back(i);
    }
    double min_stress = kNaN, min_eta = kInf;
    for (std::size_t i : flowing) {
      if (curve.points[i].eta_r < min_eta) {
        min_eta = curve.points[i].eta_r;
        min_stress = curve.points[i].stress;
      }
    }
    auto jams_later = [&](double stress) {
      return std::any_of(curve.points.begin(), curve.points.end(),
                         [&](const FlowPoint& p) { return p.state == kStateShearJammed && p.stress > stress; });
    };
    for (std::size_t i = 0; i < curve.points.size(); ++i) {
      const FlowPoint& p = curve.points[i];
      ClassifiedPoint c{p.phi, p.F_A, scaled_stress(p.stress, p.F_A), p.eta_r, kNaN, p.state, p.state};
      const auto pos = std::find(flowing.begin(), flowing.end(), i);
      if (pos != flowing.end() && flowing.size() >= 2) {
        // Local slope from the flowing neighbours (central, one-sided at the ends).
        const std::size_t k = static_cast<std::size_t>(pos - flowing.begin());
        const FlowPoint& a = curve.points[flowing[k == 0 ? 0 : k - 1]];
        const FlowPoint& b = curve.points[flowing[k + 1 == flowing.size() ? k : k + 1]];
        c.slope = std::log(b.eta_r / a.eta_r) / std::log(b.stress / a.stress);
        if (c.slope <= -options.flat_tolerance)
          c.cls = "shear_thinning";
        else if (c.slope < options.flat_tolerance)
          c.cls = p.stress > min_stress ? "thickened" : "newtonian";
        else if (c.slope < options.dst_slope)
          c.cls = "cst";
        else
          c.cls = (jams_later(p.stress) || p.phi > phi_Jmu) ? "dst_jammed" : "dst_flowing";
      }
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace jamflow::model
