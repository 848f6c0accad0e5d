#include "jamflow/model/commands.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include "jamflow/input_error.hpp"
#include "jamflow/model/fit_json.hpp"
#include "jamflow/model/flow_table.hpp"

namespace jamflow::model {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "nan"; }

std::ofstream open_output(const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
  return out;
}

void make_output_dir(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw std::runtime_error(fmt::format("out_dir '{}' cannot be created: {}", out_dir, ec.message()));
  }
}

// Model curve for one flow curve of the table, over its stress range widened by 2x each side.
void write_prediction_curve(std::ostream& out, const FlowCurve& curve, const FlowModel& model,
                            const std::string& source, int n_points) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const FlowPoint& p : curve.points) {
    const double s = scaled_stress(p.stress, p.F_A);
    if (s > 0.0) {
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
  }
  if (!(hi > 0.0)) return;
  lo *= 0.5;
  hi *= 2.0;
  for (int i = 0; i < n_points; ++i) {
    const double s = lo * std::pow(hi / lo, static_cast<double>(i) / (n_points - 1));
    const double eta = model.viscosity(curve.phi, s);
    if (!std::isfinite(eta)) continue;  // unyielded or shear jammed
    const double eta_hb = model.has_hb ? model.hb.viscosity(s) : 0.0;
    const double eta_c = model.frictional.viscosity(curve.phi, s);
    const double rate_hat = s / eta;
    fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{}\n", num(curve.phi), num(curve.F_A), num(s),
               num(unscaled_stress(s, curve.F_A)), num(model.frictional.f.value(s)), num(eta_hb), num(eta_c), num(eta),
               num(rate_hat), num(rate_hat * (1.0 + curve.F_A)), source);
  }
}

void write_predictions(const fs::path& path, const std::vector<FlowPoint>& points, const FitReport& report) {
  std::ofstream out = open_output(path);
  out << "phi,F_A,sigma_hat,stress,f,eta_hb,eta_c,eta_r,rate_hat,shear_rate,source\n";
  if (!report.frictional) return;  // nothing predicts eta_C without F_A = 0 data
  for (const FlowCurve& curve : group_flow_curves(points)) {
    FlowModel model;
    model.frictional = report.frictional->model();
    model.has_hb = false;
    std::string source = "frictional";
    for (const auto& hb : report.herschel_bulkley) {
      if (std::abs(hb.phi - curve.phi) < 1e-9 && std::abs(hb.F_A - curve.F_A) < 1e-9) {
        model.hb = hb.model();
        model.has_hb = true;
        source = "fit";
      }
    }
    if (!model.has_hb && curve.F_A > 0.0) {
      try {  // no own HB fit: interpolate sigma_y(phi), K(phi) at this F_A
        model = build_attraction_model(report, curve.F_A, report.options.interpolation).at(curve.phi);
        source = "interpolated";
        if (!std::isfinite(model.hb.sigma_y) || !std::isfinite(model.hb.K)) continue;
      } catch (const std::exception&) {
        continue;
      }
    }
    write_prediction_curve(out, curve, model, source, report.options.curve_points);
  }
}

template <class Pairs>
void write_pairs(const fs::path& path, const char* header, const Pairs& pairs) {
  std::ofstream out = open_output(path);
  out << header << '\n';
  for (const auto& [a, b] : pairs) out << num(a) << ',' << num(b) << '\n';
}

// ---------------------------------------------------------------- summary.json access

const json* find_path(const json& j, std::initializer_list<const char*> path) {
  const json* node = &j;
  for (const char* key : path) {
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &node->at(key);
  }
  return node;
}

std::string dotted(std::initializer_list<const char*> path) {
  std::string s;
  for (const char* key : path) s += (s.empty() ? "" : ".") + std::string(key);
  return s;
}

double required_number(const json& j, std::initializer_list<const char*> path, const std::string& file) {
  const json* v = find_path(j, path);
  if (!v || !v->is_number()) {
    throw InputError(fmt::format("{}: key '{}' missing or not a number", file, dotted(path)));
  }
  return v->get<double>();
}

double optional_number(const json& j, std::initializer_list<const char*> path) {
  const json* v = find_path(j, path);
  return v && v->is_number() ? v->get<double>() : kNaN;
}

/// Exit codes as `jamflow run`'s: 2 bad input (a file that is not what it should be, or data
/// that a fit cannot use: std::invalid_argument), 3 anything else (a fit that does not
/// converge, an output that cannot be written). The message is one line either way.
int report_failure(const char* command, const std::exception& error) {
  std::cerr << "jamflow " << command << ": " << error.what() << '\n';
  const bool bad_input = dynamic_cast<const InputError*>(&error) != nullptr ||
                         dynamic_cast<const std::invalid_argument*>(&error) != nullptr;
  return bad_input ? kExitBadInput : kExitFailed;
}

FitReport read_fit_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot open '{}'", path));
  return read_fit_json(in, path);
}

/// The simulated points at F_A = attraction of --table, read before anything is written.
std::vector<FlowPoint> table_points_at(const std::string& table_csv, double attraction) {
  std::vector<FlowPoint> rows;
  if (table_csv.empty()) return rows;
  for (const FlowPoint& p : read_flow_table(table_csv)) {
    if (std::abs(p.F_A - attraction) < 1e-9) rows.push_back(p);
  }
  return rows;
}

}  // namespace

// ---------------------------------------------------------------- commands

int fit_command(const std::string& table_csv, const std::string& out_dir, const FitOptions& opts) {
  try {
    if (opts.curve_points < 2) throw std::invalid_argument("curve_points must be >= 2");
    if (!(opts.n > 0.0)) throw std::invalid_argument(fmt::format("n = {} must be > 0", opts.n));
    const std::vector<FlowPoint> points = read_flow_table(table_csv);
    const FitReport report = fit_table(points, opts);
    make_output_dir(out_dir);
    open_output(fs::path(out_dir) / "fit.json") << to_json(report).dump(2) << '\n';
    write_predictions(fs::path(out_dir) / "predictions.csv", points, report);
    for (const std::string& reason : report.skipped) std::cerr << "jamflow fit: skipped: " << reason << '\n';
    return 0;
  } catch (const std::exception& error) {
    return report_failure("fit", error);
  }
}

int diagram_command(const std::string& fit_json, double attraction, const std::string& out_dir,
                    const DiagramOptions& opts) {
  try {
    if (!(attraction >= 0.0)) {
      throw std::invalid_argument(fmt::format("attraction F_A = {} must be >= 0", attraction));
    }
    const FitReport report = read_fit_file(fit_json);
    const std::vector<FlowPoint> rows = table_points_at(opts.table_csv, attraction);
    const AttractionModel model = build_attraction_model(report, attraction, report.options.interpolation);
    const StateDiagram d = compute_state_diagram(model, opts);
    make_output_dir(out_dir);
    const fs::path dir(out_dir);
    json summary{{"F_A", d.F_A},
                 {"phi_J_0", d.phi_J0},
                 {"phi_J_mu", d.phi_Jmu},
                 {"phi_y_m", std::isfinite(d.phi_y_m) ? json(d.phi_y_m) : json(nullptr)},
                 {"phi_flow_max", std::isfinite(d.phi_flow_max) ? json(d.phi_flow_max) : json(nullptr)},
                 {"phi_C", std::isfinite(d.phi_C) ? json(d.phi_C) : json(nullptr)},
                 {"sigma_y_form", to_string(model.sigma_y.form)},
                 {"stress_unit", "sigma_hat = (sigma/sigma0)/(1 + F_A)"},
                 {"files", {"yield_line.csv", "jamming_line.csv", "shear_jamming_line.csv", "dst_line.csv"}}};
    write_pairs(dir / "yield_line.csv", "phi,sigma_hat_y", d.yield_line);
    write_pairs(dir / "jamming_line.csv", "sigma_hat,phi_m", d.jamming_line);
    write_pairs(dir / "shear_jamming_line.csv", "phi,sigma_hat_sj", d.shear_jamming_line);
    {
      std::ofstream out = open_output(dir / "dst_line.csv");
      out << "phi,sigma_hat_low,sigma_hat_high\n";
      for (const auto& p : d.dst_line) {
        out << num(p.phi) << ',' << num(p.sigma_hat_low) << ',' << num(p.sigma_hat_high) << '\n';
      }
    }
    if (!opts.table_csv.empty()) {
      std::ofstream out = open_output(dir / "points.csv");
      out << "phi,F_A,sigma_hat,eta_r,slope,state,class\n";
      for (const auto& c : classify_points(rows, d.phi_Jmu, opts)) {
        out << num(c.phi) << ',' << num(c.F_A) << ',' << num(c.sigma_hat) << ',' << num(c.eta_r) << ',' << num(c.slope)
            << ',' << c.state << ',' << c.cls << '\n';
      }
      summary["files"].push_back("points.csv");
    }
    open_output(dir / "diagram.json") << summary.dump(2) << '\n';
    return 0;
  } catch (const std::exception& error) {
    return report_failure("diagram", error);
  }
}

FlowPoint read_run_summary(const std::string& run_dir) {
  const fs::path file = fs::path(run_dir) / "summary.json";
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("cannot open '{}'", file.string()));
  return read_run_summary(in, file.string(), run_dir);
}

FlowPoint read_run_summary(std::istream& in, const std::string& name, const std::string& run_dir) {
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: invalid JSON: {}", name, e.what()));
  }
  FlowPoint p;
  const json* state = find_path(j, {"state"});
  if (!state || !state->is_string() || !is_known_state(state->get<std::string>())) {
    throw InputError(fmt::format("{}: key 'state' missing or not one of flowing, unyielded, shear_jammed", name));
  }
  p.state = state->get<std::string>();
  p.stress = required_number(j, {"stress"}, name);
  p.phi = required_number(j, {"scene", "particles", "volume_fraction"}, name);
  p.N = optional_number(j, {"scene", "particles", "count"});
  // No attraction block: a non-cohesive run.
  const double attraction = optional_number(j, {"scene", "attraction", "contact_force"});
  p.F_A = std::isfinite(attraction) ? attraction : 0.0;
  p.shear_rate = optional_number(j, {"shear_rate", "mean"});
  p.shear_rate_err = optional_number(j, {"shear_rate", "stderr"});
  p.eta_r = optional_number(j, {"eta_r", "mean"});
  p.eta_r_err = optional_number(j, {"eta_r", "stderr"});
  p.N1 = optional_number(j, {"N1", "mean"});
  p.N1_err = optional_number(j, {"N1", "stderr"});
  p.N2 = optional_number(j, {"N2", "mean"});
  p.N2_err = optional_number(j, {"N2", "stderr"});
  p.frictional_fraction = optional_number(j, {"frictional_fraction", "mean"});
  p.frictional_fraction_err = optional_number(j, {"frictional_fraction", "stderr"});
  // Every contribution the run reports, by name (its stress breakdown, pairs/kinds.hpp).
  if (const json* parts = find_path(j, {"eta_contributions"}); parts && parts->is_object())
    for (const auto& item : parts->items())
      p.contributions[item.key()] = optional_number(j, {"eta_contributions", item.key().c_str(), "mean"});
  p.run_dir = run_dir;
  if (p.flowing() && !std::isfinite(p.eta_r)) {
    throw InputError(fmt::format("{}: flowing run without 'eta_r.mean'", name));
  }
  return p;
}

int collect_command(const std::vector<std::string>& run_dirs, std::ostream& out) {
  try {
    if (run_dirs.empty()) throw std::invalid_argument("collect: no run folders given");
    std::vector<FlowPoint> rows;
    for (const std::string& dir : run_dirs) rows.push_back(read_run_summary(dir));
    write_flow_table(rows, out);
    return 0;
  } catch (const std::exception& error) {
    return report_failure("collect", error);
  }
}

}  // namespace jamflow::model
