// LF_DEM text configurations (docs/method.md section 10); axis mapping in lfdem_format.hpp.
#include "jamflow/particles/lfdem_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/input_error.hpp"
#include "jamflow/particles/plausibility.hpp"

namespace jamflow {
namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& what) {
  throw InputError("LF_DEM configuration " + path + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

/// Whitespace-separated tokens of a header line, without the leading '#'.
std::vector<std::string> header_tokens(const std::string& text) {
  const std::size_t hash = text.find_first_not_of(" \t");
  std::istringstream in(hash == std::string::npos ? std::string() : text.substr(hash + 1));
  std::vector<std::string> tokens;
  for (std::string t; in >> t;) tokens.push_back(t);
  return tokens;
}

/// getline without a trailing carriage return (files written on Windows).
bool get_line(std::istream& in, std::string& text) {
  if (!std::getline(in, text)) return false;
  if (!text.empty() && text.back() == '\r') text.pop_back();
  return true;
}

bool is_header(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t");
  return first != std::string::npos && text[first] == '#';
}

bool is_blank(const std::string& text) { return text.find_first_not_of(" \t\r") == std::string::npos; }

/// Parse a whole token as a finite double; false if it is not one.
bool parse_double(const std::string& token, double& value) {
  std::size_t used = 0;
  try {
    value = std::stod(token, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == token.size() && std::isfinite(value);
}

/// The key -> value map of the two header lines.
std::map<std::string, double> read_header(std::istream& in, const std::string& path) {
  std::string keys_line, values_line;
  if (!get_line(in, keys_line) || !is_header(keys_line))
    fail(path, 1, "expected the key line '# np1 np2 vf lx ly lz ...'");
  if (!get_line(in, values_line) || !is_header(values_line))
    fail(path, 2, "expected the value line '# <np1> <np2> ...'");
  const std::vector<std::string> keys = header_tokens(keys_line), values = header_tokens(values_line);
  if (keys.size() != values.size()) {
    fail(path, 2, std::to_string(values.size()) + " values for " + std::to_string(keys.size()) + " keys");
  }
  std::map<std::string, double> header;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    double v = 0.0;
    if (!parse_double(values[k], v)) fail(path, 2, "value '" + values[k] + "' of key " + keys[k] + " is not a number");
    header[keys[k]] = v;
  }
  for (const char* required : {"np1", "np2", "lx", "ly", "lz"}) {
    if (header.count(required) == 0) fail(path, 1, std::string("missing header key ") + required);
  }
  return header;
}

std::size_t particle_count(const std::map<std::string, double>& header, const std::string& key,
                           const std::string& path) {
  const double v = header.at(key);
  if (!(v >= 0.0 && v == std::floor(v) && v < 1e12)) fail(path, 2, key + " = " + std::to_string(v) + " is not a count");
  return static_cast<std::size_t>(v);
}

/// The header's vf, if given, must be the volume fraction of the particles listed: a
/// header from another file, or a box edge damaged in the header, disagree with the body.
/// 1 % tolerance: LF_DEM writes vf with few digits.
void check_header_volume_fraction(const std::map<std::string, double>& header, const Configuration& conf,
                                  const std::string& path) {
  if (header.count("vf") == 0 || conf.size() == 0) return;
  const double vf = header.at("vf"), body = conf.volume_fraction();
  if (!(std::abs(body - vf) <= 0.01 * std::abs(vf)))
    fail(path, 2,
         "header vf = " + std::to_string(vf) + " but the particles listed fill " + std::to_string(body) +
             " of the box");
}

}  // namespace

Configuration read_lfdem_configuration(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, 0, "cannot open file");
  return read_lfdem_configuration(in, path);
}

Configuration read_lfdem_configuration(std::istream& in, const std::string& path) {
  const std::map<std::string, double> header = read_header(in, path);
  const std::size_t expected = particle_count(header, "np1", path) + particle_count(header, "np2", path);

  Configuration conf;
  // LF_DEM: x flow, y vorticity, z gradient -> ours: x flow, y gradient, z vorticity.
  conf.box = Box{header.at("lx"), header.at("lz"), header.at("ly")};
  if (!(conf.box.lx > 0.0 && conf.box.ly > 0.0 && conf.box.lz > 0.0)) {
    fail(path, 2, "box edges lx, ly, lz must be > 0 (3D configurations only)");
  }
  // LF_DEM's shift along the flow direction: `disp` in generated files, `dispx` in others.
  double shift = 0.0;
  if (header.count("dispx"))
    shift = header.at("dispx");
  else if (header.count("disp"))
    shift = header.at("disp");
  if (header.count("dispy") && header.at("dispy") != 0.0) {
    fail(path, 2, "dispy != 0 (shear not along x) is not supported");
  }
  conf.strain = shift / conf.box.ly;  // shift = strain * Ly (docs/conventions.md)

  std::string text;
  std::size_t line = 2;
  std::vector<std::size_t> lines;  // file line of each particle, for messages
  while (get_line(in, text)) {
    ++line;
    if (is_blank(text)) continue;
    std::istringstream fields(text);
    std::vector<std::string> tokens;
    for (std::string t; fields >> t;) tokens.push_back(t);
    double v[4];
    if (tokens.size() != 4) fail(path, line, "expected 4 columns 'x y z a', found " + std::to_string(tokens.size()));
    for (int k = 0; k < 4; ++k) {
      if (!parse_double(tokens[k], v[k])) fail(path, line, "'" + tokens[k] + "' is not a number");
    }
    if (!(v[3] > 0.0)) fail(path, line, "radius must be > 0");
    // A body longer than the header announces is refused at once, not after reading it all.
    if (conf.size() == expected)
      fail(path, line, "more particle lines than the header's np1 + np2 = " + std::to_string(expected));
    conf.position.push_back({v[0], v[2], v[1]});  // ours.y = theirs.z, ours.z = theirs.y
    conf.radius.push_back(v[3]);
    lines.push_back(line);
  }
  if (conf.size() != expected) {
    fail(path, 0, std::to_string(conf.size()) + " particle lines, header says np1 + np2 = " + std::to_string(expected));
  }
  check_header_volume_fraction(header, conf, path);
  const std::string problem =
      implausibility(conf, [&](std::size_t k) { return "particle on line " + std::to_string(lines[k]); });
  if (!problem.empty()) fail(path, 0, problem);
  // Wrapped only once checked: a coordinate of 1e300 must be refused, not folded into the box.
  const LeesEdwards le(conf.box, conf.strain);
  for (Vec3& p : conf.position) le.wrap(p);
  return conf;
}

void write_lfdem_configuration(const std::string& path, const Configuration& conf) {
  if (conf.position.size() != conf.radius.size()) {
    throw std::runtime_error("write_lfdem_configuration " + path + ": position and radius sizes differ");
  }
  const double a_min = conf.size() > 0 ? *std::min_element(conf.radius.begin(), conf.radius.end()) : 0.0;
  std::size_t n1 = 0;
  double v1 = 0.0, v2 = 0.0;
  for (double a : conf.radius) {
    const double v = 4.0 / 3.0 * kPi * a * a * a;
    if (a == a_min) {
      ++n1;
      v1 += v;
    } else {
      v2 += v;
    }
  }
  const double volume = conf.box.volume();
  const double shift = LeesEdwards(conf.box, conf.strain).shift();

  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw std::runtime_error("write_lfdem_configuration: cannot open " + tmp + " for writing");
  // Our box (lx, ly, lz) = their (lx, lz, ly).
  std::fprintf(f, "# np1 np2 vf lx ly lz vf1 vf2 disp\n");
  std::fprintf(f, "# %zu %zu %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", n1, conf.size() - n1, (v1 + v2) / volume,
               conf.box.lx, conf.box.lz, conf.box.ly, v1 / volume, v2 / volume, shift);
  for (std::size_t k = 0; k < conf.size(); ++k) {
    const Vec3& p = conf.position[k];
    std::fprintf(f, "%.17g %.17g %.17g %.17g\n", p.x, p.z, p.y, conf.radius[k]);
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error("write_lfdem_configuration: error while writing " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("write_lfdem_configuration: cannot rename " + tmp + " to " + path);
  }
}

}  // namespace jamflow
