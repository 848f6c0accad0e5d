#include "jamflow/model/flow_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "jamflow/input_error.hpp"

namespace jamflow::model {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, ',')) {
    const auto first = field.find_first_not_of(" \t\r");
    const auto last = field.find_last_not_of(" \t\r");
    fields.push_back(first == std::string::npos ? "" : field.substr(first, last - first + 1));
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double parse_number(const std::string& text, const std::string& where) {
  if (text.empty() || text == "nan" || text == "NaN") return kNaN;
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
    return value;
  } catch (const std::exception&) {
    throw InputError(fmt::format("{}: '{}' is not a number", where, text));
  }
}

// Member pointer for each numeric column.
const std::map<std::string, double FlowPoint::*>& numeric_columns() {
  static const std::map<std::string, double FlowPoint::*> columns = {
      {"phi", &FlowPoint::phi},
      {"F_A", &FlowPoint::F_A},
      {"N", &FlowPoint::N},
      {"stress", &FlowPoint::stress},
      {"shear_rate", &FlowPoint::shear_rate},
      {"shear_rate_err", &FlowPoint::shear_rate_err},
      {"eta_r", &FlowPoint::eta_r},
      {"eta_r_err", &FlowPoint::eta_r_err},
      {"N1", &FlowPoint::N1},
      {"N1_err", &FlowPoint::N1_err},
      {"N2", &FlowPoint::N2},
      {"N2_err", &FlowPoint::N2_err},
      {"frictional_fraction", &FlowPoint::frictional_fraction},
      {"frictional_fraction_err", &FlowPoint::frictional_fraction_err},
  };
  return columns;
}

// Contributions every table has a column for, in this order (they were fixed columns before
// contributions were keyed by name; committed tables and plots rely on their places).
const std::vector<std::string>& standard_contributions() {
  static const std::vector<std::string> names = {"hydrodynamic", "contact", "repulsion", "attraction"};
  return names;
}

/// The contribution name of a table column, or "" if it is none.
std::string contribution_of_column(const std::string& column) {
  if (column == "eta_hydro") return "hydrodynamic";
  if (column.rfind("eta_", 0) != 0 || column == "eta_r" || column == "eta_r_err") return "";
  return column.substr(4);
}

/// Values no run can have produced: the fits would take them as data. Missing optional
/// columns stay NaN; a flowing row needs its viscosity.
void check_row(const FlowPoint& p, const std::string& where) {
  auto refuse = [&](const char* column, double v, const char* allowed) {
    throw InputError(fmt::format("{} column {}: {} is out of range; allowed: {}", where, column, v, allowed));
  };
  if (!(p.phi > 0.0 && p.phi < 1.0)) refuse("phi", p.phi, "(0, 1)");
  if (!(std::isfinite(p.F_A) && p.F_A >= 0.0)) refuse("F_A", p.F_A, "finite, >= 0");
  if (!std::isfinite(p.stress)) refuse("stress", p.stress, "finite");
  if (p.flowing() && !(std::isfinite(p.eta_r) && p.eta_r > 0.0))
    refuse("eta_r", p.eta_r, "finite, > 0 in a flowing row");
  for (const auto& [name, member] : numeric_columns()) {
    const double v = p.*member;
    if (std::isinf(v)) refuse(name.c_str(), v, "finite, or empty / nan when missing");
  }
  for (const auto& [name, v] : p.contributions)
    if (std::isinf(v)) refuse(contribution_column(name).c_str(), v, "finite, or empty / nan when missing");
}

std::string format_number(double value) {
  return std::isfinite(value) ? fmt::format("{:.10g}", value) : std::string("nan");
}

}  // namespace

bool is_known_state(const std::string& state) {
  return state == kStateFlowing || state == kStateUnyielded || state == kStateShearJammed;
}

double FlowPoint::contribution(const std::string& name) const {
  const auto it = contributions.find(name);
  return it == contributions.end() ? kNaN : it->second;
}

std::string contribution_column(const std::string& name) {
  return name == "hydrodynamic" ? "eta_hydro" : "eta_" + name;
}

const std::vector<std::string>& flow_table_columns() {
  static const std::vector<std::string> columns = flow_table_columns(std::vector<FlowPoint>{});
  return columns;
}

std::vector<std::string> flow_table_columns(const std::vector<FlowPoint>& points) {
  std::vector<std::string> columns = {
      "phi",       "F_A", "N",      "stress", "shear_rate", "shear_rate_err",      "eta_r",
      "eta_r_err", "N1",  "N1_err", "N2",     "N2_err",     "frictional_fraction", "frictional_fraction_err"};
  std::vector<std::string> names = standard_contributions();
  std::set<std::string> further;
  for (const FlowPoint& p : points)
    for (const auto& [name, value] : p.contributions)
      if (std::find(names.begin(), names.end(), name) == names.end()) further.insert(name);
  names.insert(names.end(), further.begin(), further.end());
  for (const auto& name : names) columns.push_back(contribution_column(name));
  columns.push_back("state");
  columns.push_back("run_dir");
  return columns;
}

std::vector<FlowPoint> read_flow_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot open table '{}'", path));
  return read_flow_table(in, path);
}

std::vector<FlowPoint> read_flow_table(std::istream& in, const std::string& source_name) {
  std::string line;
  if (!std::getline(in, line)) {
    throw InputError(fmt::format("{}: empty table (no header line)", source_name));
  }
  const std::vector<std::string> header = split_csv_line(line);
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < header.size(); ++i) index[header[i]] = i;
  for (const char* required : {"phi", "F_A", "stress", "eta_r", "eta_r_err", "frictional_fraction", "state"}) {
    if (!index.count(required)) {
      throw InputError(fmt::format("{}:1: required column '{}' missing from header", source_name, required));
    }
  }
  std::vector<FlowPoint> points;
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> fields = split_csv_line(line);
    if (fields.size() != header.size()) {
      throw InputError(
          fmt::format("{}:{}: {} fields, header has {}", source_name, line_number, fields.size(), header.size()));
    }
    FlowPoint point;
    for (const auto& [name, member] : numeric_columns()) {
      const auto it = index.find(name);
      point.*member = it == index.end() ? kNaN
                                        : parse_number(fields[it->second],
                                                       fmt::format("{}:{} column {}", source_name, line_number, name));
    }
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::string name = contribution_of_column(header[c]);
      if (!name.empty())
        point.contributions[name] = parse_number(fields[c],
                                                 fmt::format("{}:{} column {}", source_name, line_number, header[c]));
    }
    point.state = fields[index.at("state")];
    if (!is_known_state(point.state)) {
      throw InputError(fmt::format("{}:{}: state '{}' unknown; allowed: flowing, unyielded, shear_jammed", source_name,
                                   line_number, point.state));
    }
    check_row(point, fmt::format("{}:{}", source_name, line_number));
    if (index.count("run_dir")) point.run_dir = fields[index.at("run_dir")];
    points.push_back(point);
  }
  return points;
}

void write_flow_table(const std::vector<FlowPoint>& points, std::ostream& out) {
  const std::vector<std::string> columns = flow_table_columns(points);
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n';
  for (const FlowPoint& p : points) {
    for (const std::string& name : columns) {
      if (name == "state") {
        out << p.state;
      } else if (name == "run_dir") {
        out << p.run_dir;
      } else if (const std::string part = contribution_of_column(name); !part.empty()) {
        out << format_number(p.contribution(part));
      } else {
        out << format_number(p.*numeric_columns().at(name));
      }
      out << (name == columns.back() ? "\n" : ",");
    }
  }
}

std::vector<FlowCurve> group_flow_curves(const std::vector<FlowPoint>& points) {
  std::vector<FlowCurve> curves;
  for (const FlowPoint& p : points) {
    auto it = std::find_if(curves.begin(), curves.end(), [&](const FlowCurve& c) {
      return std::abs(c.phi - p.phi) < 1e-9 && std::abs(c.F_A - p.F_A) < 1e-9;
    });
    if (it == curves.end()) {
      curves.push_back(FlowCurve{p.phi, p.F_A, {}});
      it = std::prev(curves.end());
    }
    it->points.push_back(p);
  }
  for (FlowCurve& c : curves) {
    std::sort(c.points.begin(), c.points.end(),
              [](const FlowPoint& a, const FlowPoint& b) { return a.stress < b.stress; });
  }
  std::sort(curves.begin(), curves.end(),
            [](const FlowCurve& a, const FlowCurve& b) { return a.F_A != b.F_A ? a.F_A < b.F_A : a.phi < b.phi; });
  return curves;
}

}  // namespace jamflow::model
