// Campaign files -> CampaignSpec -> points (docs/campaigns.md).
#include "jamflow/campaign/spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "jamflow/config/one_line.hpp"
#include "jamflow/simulation/model_from_scene.hpp"

namespace jamflow::campaign {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& problem, const std::string& allowed) {
  throw CampaignError(config::one_line("campaign: " + where + ": " + problem + "; allowed: " + allowed));
}

std::string describe(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

// --- alias table (docs/campaigns.md keeps the same list, in the same order) ------------

struct AliasEntry {
  const char* key;
  const char* alias;
};
// The order is the order of the parts of a folder name and of the axes (outermost first);
// keys without an entry come after these and before the shear entries, which stay last so
// that the points of one flow curve are consecutive.
constexpr AliasEntry kAliases[] = {
    {"particles.volume_fraction", "phi"},
    {"attraction.contact_force", "FA"},
    {"particles.count", "N"},
    {"particles.seed", "seed"},
    {"contact.friction", "mu"},
    {"particles.size_ratio", "ratio"},
    {"repulsion.debye_length", "lambda"},
    {"attraction.smoothing", "H"},
    {"contact.kn", "kn"},
    {"shear.strain", "strain"},
    {"shear.rate", "rate"},
    {"shear.stress", "stress"},
};
constexpr std::size_t kFirstShearAlias = 10;  // index of "shear.rate" in kAliases

std::size_t axis_rank(const std::string& key) {
  for (std::size_t i = 0; i < std::size(kAliases); ++i)
    if (key == kAliases[i].key) return i < kFirstShearAlias ? i : 1000 + i;
  return 500;  // unknown keys: between the table entries and the shear keys
}

bool is_scene_key(const std::string& key) {
  for (const auto& k : config::scene_keys(simulation::scene_schema()))
    if (k.section + "." + k.key == key) return true;
  return false;
}

// --- value formatting -------------------------------------------------------------------

std::string format_g(double v, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

/// Shortest decimal text that reads back as exactly `v`, kept a TOML float (".0" added).
std::string toml_float(double v) {
  if (!std::isfinite(v)) fail("sweep", "non-finite value", "finite numbers");
  std::string s;
  for (int p = 15; p <= 17; ++p) {
    s = format_g(v, p);
    if (std::strtod(s.c_str(), nullptr) == v) break;
  }
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string toml_basic_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// Folder-name text: letters, digits and . + - only (anything else becomes '-').
std::string sanitise_label(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-';
    out += ok ? c : '-';
  }
  return out.empty() ? std::string("-") : out;
}

SweepValue scalar_value(const toml::node& node, const std::string& where) {
  SweepValue v;
  if (auto i = node.as_integer()) {
    v.toml = std::to_string(i->get());
    v.number = static_cast<double>(i->get());
  } else if (auto f = node.as_floating_point()) {
    v.toml = toml_float(f->get());
    v.number = f->get();
  } else if (auto b = node.as_boolean()) {
    v.toml = b->get() ? "true" : "false";
    v.label = v.toml;
  } else if (auto s = node.as_string()) {
    v.toml = toml_basic_string(s->get());
    v.label = sanitise_label(s->get());
  } else {
    fail(where, "expected a number, string or boolean, got " + describe(node),
         "a value, an array of values, or { log_from, log_to, points } / { from, to, points }");
  }
  return v;
}

double number_in(const toml::table& t, const char* name, const std::string& where) {
  const toml::node* n = t.get(name);
  if (!n) fail(where, std::string("missing '") + name + "'", "{ log_from, log_to, points } or { from, to, points }");
  if (auto f = n->as_floating_point()) return f->get();
  if (auto i = n->as_integer()) return static_cast<double>(i->get());
  fail(where + "." + name, "expected a number, got " + describe(*n), "a number");
}

/// { log_from = a, log_to = b, points = n }: n values equally spaced in log(value);
/// { from = a, to = b, points = n }: n values equally spaced. Endpoints are exact.
std::vector<SweepValue> range_values(const toml::table& t, const std::string& where) {
  const bool log = t.contains("log_from") || t.contains("log_to");
  const std::string allowed = log ? "{ log_from > 0, log_to > 0, points in [1, 10000] }"
                                  : "{ from, to, points in [1, 10000] }";
  for (const auto& [k, _] : t) {
    const std::string name(k.str());
    const bool known = name == "points" ||
                       (log ? (name == "log_from" || name == "log_to") : (name == "from" || name == "to"));
    if (!known) fail(where + "." + name, "unknown range key", allowed);
  }
  const double a = number_in(t, log ? "log_from" : "from", where);
  const double b = number_in(t, log ? "log_to" : "to", where);
  const toml::node* pn = t.get("points");
  if (!pn || !pn->is_integer()) fail(where + ".points", "missing or not an integer", allowed);
  const std::int64_t n = pn->as_integer()->get();
  if (n < 1 || n > 10000) fail(where + ".points", std::to_string(n) + " is out of range", allowed);
  if (log && (!(a > 0) || !(b > 0))) fail(where, "log range bounds must be positive", allowed);
  std::vector<SweepValue> values;
  for (std::int64_t i = 0; i < n; ++i) {
    double x = a;
    if (n > 1 && i > 0) {
      const double s = static_cast<double>(i) / static_cast<double>(n - 1);
      x = log ? std::exp(std::log(a) + s * (std::log(b) - std::log(a))) : a + s * (b - a);
      if (i == n - 1) x = b;
    }
    SweepValue v;
    v.toml = toml_float(x);
    v.number = x;
    values.push_back(v);
  }
  return values;
}

bool is_range_table(const toml::table& t) {
  return t.contains("log_from") || t.contains("log_to") || t.contains("from") || t.contains("to") ||
         t.contains("points");
}

/// Number labels with %g; if two values of the axis would share a label, the precision
/// is raised (deterministically) until they differ.
void label_numbers(Axis& axis) {
  for (int precision = 6; precision <= 17; ++precision) {
    std::set<std::string> seen;
    bool unique = true;
    for (auto& v : axis.values) {
      if (v.number && v.toml.find_first_of(".eE") == std::string::npos && v.toml.find("inf") == std::string::npos)
        v.label = v.toml;  // integers as written
      else if (v.number)
        v.label = format_g(*v.number, precision);
      unique = unique && seen.insert(v.label).second;
    }
    if (unique) return;
  }
  fail("sweep." + axis.key, "two values give the same folder label", "distinct values");
}

Axis parse_axis(const std::string& key, const toml::node& node) {
  const std::string where = "sweep." + key;
  Axis axis;
  axis.key = key;
  axis.alias = alias_for_key(key);
  if (auto arr = node.as_array()) {
    if (arr->empty()) fail(where, "empty array", "at least one value");
    for (std::size_t i = 0; i < arr->size(); ++i)
      axis.values.push_back(scalar_value(*arr->get(i), where + "[" + std::to_string(i) + "]"));
  } else if (auto t = node.as_table()) {
    axis.values = range_values(*t, where);
  } else {
    axis.values.push_back(scalar_value(node, where));
  }
  std::set<std::string> seen;
  for (const auto& v : axis.values)
    if (!seen.insert(v.toml).second) fail(where, "duplicate value " + v.toml, "distinct values");
  label_numbers(axis);
  return axis;
}

/// [sweep] and [fixed] accept both quoted keys ("shear.stress" = ...) and sub-tables
/// ([sweep.shear] stress = ... , or unquoted dotted keys): both flatten to "section.key".
std::vector<std::pair<std::string, const toml::node*>> flatten(const toml::table& table, const std::string& where) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (const auto& [k, node] : table) {
    const std::string name(k.str());
    const toml::table* sub = node.as_table();
    if (sub && !is_range_table(*sub) && name.find('.') == std::string::npos) {
      for (const auto& [k2, node2] : *sub) out.emplace_back(name + "." + std::string(k2.str()), &node2);
    } else {
      out.emplace_back(name, &node);
    }
  }
  for (const auto& [key, _] : out)
    if (!is_scene_key(key))
      fail(where + " key '" + key + "'", "not a scene key", "section.key from docs/scene-keys.md");
  return out;
}

const toml::table* table_in(const toml::table& root, const char* name) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  if (!n->is_table()) fail(name, "expected a table, got " + describe(*n), std::string("a [") + name + "] table");
  return n->as_table();
}

std::string string_in(const toml::table& t, const std::string& section, const char* key, bool required,
                      const std::string& fallback = "") {
  const toml::node* n = t.get(key);
  if (!n) {
    if (required) fail(section + "." + key, "missing", "a string");
    return fallback;
  }
  if (!n->is_string()) fail(section + "." + key, "expected a string, got " + describe(*n), "a string");
  return n->as_string()->get();
}

void check_keys(const toml::table& t, const std::string& section, const std::vector<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  for (const auto& [k, _] : t)
    if (std::find(allowed.begin(), allowed.end(), std::string(k.str())) == allowed.end())
      fail(section + "." + std::string(k.str()), "unknown key", list);
}

ClusterSettings parse_cluster(const toml::table& t, const fs::path& campaign_dir) {
  check_keys(t, "cluster",
             {"nodes", "time", "partition", "account", "queue", "modules", "launcher", "max_concurrent", "templates"});
  ClusterSettings c;
  if (const toml::node* n = t.get("nodes")) {
    if (!n->is_integer() || n->as_integer()->get() < 1) fail("cluster.nodes", "expected an integer >= 1", ">= 1");
    c.nodes = static_cast<int>(n->as_integer()->get());
  }
  if (const toml::node* n = t.get("max_concurrent")) {
    if (!n->is_integer() || n->as_integer()->get() < 0)
      fail("cluster.max_concurrent", "expected an integer >= 0", ">= 0");
    c.max_concurrent = static_cast<int>(n->as_integer()->get());
  }
  c.time = string_in(t, "cluster", "time", false, c.time);
  c.partition = string_in(t, "cluster", "partition", false);
  c.account = string_in(t, "cluster", "account", false);
  c.queue = string_in(t, "cluster", "queue", false);
  c.launcher = string_in(t, "cluster", "launcher", false);
  const std::string templates = string_in(t, "cluster", "templates", false);
  if (!templates.empty()) c.templates_dir = fs::absolute(campaign_dir / templates).lexically_normal().string();
  if (const toml::node* n = t.get("modules")) {
    const toml::array* arr = n->as_array();
    if (!arr) fail("cluster.modules", "expected an array of strings, got " + describe(*n), "[\"name/version\", ...]");
    for (const auto& m : *arr) {
      if (!m.is_string()) fail("cluster.modules", "expected strings, got " + describe(m), "[\"name/version\", ...]");
      c.modules.push_back(m.as_string()->get());
    }
  }
  for (const std::string* s : {&c.time, &c.partition, &c.account, &c.queue})
    if (s->find_first_of("\n\r\"'`$\\ ") != std::string::npos)
      fail("cluster", "value '" + *s + "' contains spaces, quotes or shell characters", "plain words");
  return c;
}

/// Continuation runs each flow curve upward in |stress| (docs/campaigns.md).
void order_stress_axis_for_continuation(Axis& axis) {
  for (const auto& v : axis.values)
    if (!v.number) fail("sweep.shear.stress", "continuation needs numeric stresses", "numbers");
  std::stable_sort(axis.values.begin(), axis.values.end(), [](const SweepValue& a, const SweepValue& b) {
    return std::fabs(*a.number) < std::fabs(*b.number);
  });
}

/// Every point is validated (its scene parsed) before anything runs, and gets a folder: a
/// sweep of more points than this is a typo (points = 10000 on three axes), not a campaign.
constexpr double kMaxPoints = 100000;

void check_point_count(const std::vector<Axis>& axes) {
  double total = 1.0;  // in double: the product of the axis lengths may overflow
  for (const auto& a : axes) total *= static_cast<double>(a.values.size());
  if (total > kMaxPoints)
    fail("sweep", format_g(total, 6) + " points", "at most " + format_g(kMaxPoints, 6) + " points in all");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CampaignError("campaign: cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string alias_for_key(const std::string& key) {
  for (const auto& a : kAliases)
    if (key == a.key) return a.alias;
  const auto dot = key.find('.');
  const std::string bare = key.substr(dot + 1);
  int owners = 0;
  for (const auto& k : config::scene_keys(simulation::scene_schema())) owners += k.key == bare ? 1 : 0;
  for (const auto& a : kAliases) owners += bare == a.alias ? 1 : 0;
  return owners <= 1 ? bare : key.substr(0, dot) + "-" + bare;
}

CampaignSpec campaign_from_string(const std::string& text, const std::string& campaign_file) {
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(campaign_file));
  } catch (const toml::parse_error& e) {
    std::string msg(e.description());
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    throw CampaignError("campaign: " + campaign_file + ":" + std::to_string(e.source().begin.line) + ":" +
                        std::to_string(e.source().begin.column) + ": " + msg);
  }
  check_keys(root, "campaign file", {"campaign", "sweep", "fixed", "options", "cluster"});
  CampaignSpec spec;
  spec.campaign_file = fs::absolute(campaign_file).lexically_normal().string();
  const fs::path dir = fs::path(spec.campaign_file).parent_path();

  const toml::table* head = table_in(root, "campaign");
  if (!head) fail("campaign", "missing [campaign] table", "[campaign] with name and base");
  check_keys(*head, "campaign", {"name", "base", "out"});
  spec.name = string_in(*head, "campaign", "name", true);
  if (spec.name.empty() ||
      spec.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._+-") !=
          std::string::npos)
    fail("campaign.name", "'" + spec.name + "' is not a plain name", "letters, digits, '.', '_', '+', '-'");
  spec.base_scene = fs::absolute(dir / string_in(*head, "campaign", "base", true)).lexically_normal().string();
  std::error_code ec;
  if (!fs::is_regular_file(spec.base_scene, ec))
    fail("campaign.base", "file '" + spec.base_scene + "' does not exist",
         "a scene file, relative to the campaign file");
  spec.out_dir =
      fs::absolute(dir / string_in(*head, "campaign", "out", false, "runs/" + spec.name)).lexically_normal().string();

  if (const toml::table* sweep = table_in(root, "sweep"))
    for (const auto& [key, node] : flatten(*sweep, "sweep")) spec.axes.push_back(parse_axis(key, *node));
  std::stable_sort(spec.axes.begin(), spec.axes.end(), [](const Axis& a, const Axis& b) {
    const auto ra = axis_rank(a.key), rb = axis_rank(b.key);
    return ra != rb ? ra < rb : a.key < b.key;
  });
  std::set<std::string> aliases;
  for (const auto& a : spec.axes)
    if (!aliases.insert(a.alias).second) fail("sweep." + a.key, "alias '" + a.alias + "' used twice", "distinct keys");

  if (const toml::table* fixed = table_in(root, "fixed")) {
    for (const auto& [key, node] : flatten(*fixed, "fixed")) {
      for (const auto& a : spec.axes)
        if (a.key == key) fail("fixed." + key, "also swept in [sweep]", "a key in [sweep] or in [fixed], not both");
      if (node->is_array() || node->is_table())
        fail("fixed." + key, "expected one value, got " + describe(*node), "a number, string or boolean");
      spec.fixed.push_back(key + "=" + scalar_value(*node, "fixed." + key).toml);
    }
  }

  if (const toml::table* options = table_in(root, "options")) {
    check_keys(*options, "options", {"continuation", "continue_from"});
    if (const toml::node* n = options->get("continuation")) {
      if (!n->is_boolean()) fail("options.continuation", "expected a boolean, got " + describe(*n), "true, false");
      spec.continuation = n->as_boolean()->get();
    }
    if (const toml::node* n = options->get("continue_from")) {
      const std::string allowed = "\"previous\", \"last_flowing\"";
      if (!n->is_string()) fail("options.continue_from", "expected a string, got " + describe(*n), allowed);
      const std::string v = n->as_string()->get();
      if (v == "previous")
        spec.continue_from = ContinueFrom::previous;
      else if (v == "last_flowing")
        spec.continue_from = ContinueFrom::last_flowing;
      else
        fail("options.continue_from", "unknown value \"" + v + "\"", allowed);
      if (!spec.continuation) fail("options.continue_from", "needs continuation = true", "continuation = true");
    }
  }
  if (spec.continuation) {
    auto stress = std::find_if(spec.axes.begin(), spec.axes.end(),
                               [](const Axis& a) { return a.key == "shear.stress"; });
    if (stress == spec.axes.end())
      fail("options.continuation", "needs a shear.stress axis in [sweep]", "false without a stress sweep");
    for (const auto& a : spec.axes)
      if (a.key == "particles.configuration")
        fail("sweep.particles.configuration", "cannot be swept with continuation", "continuation = false");
    order_stress_axis_for_continuation(*stress);
  }
  if (const toml::table* cluster = table_in(root, "cluster")) spec.cluster = parse_cluster(*cluster, dir);
  check_point_count(spec.axes);
  return spec;
}

CampaignSpec load_campaign(const std::string& path) { return campaign_from_string(read_text(path), path); }

std::vector<Point> expand_points(const CampaignSpec& spec) {
  std::size_t total = 1;
  for (const auto& a : spec.axes) total *= a.values.size();
  const std::size_t chain_length = spec.continuation ? spec.axes.back().values.size() : 1;
  std::vector<Point> points(total);
  std::set<std::string> folders;
  for (std::size_t p = 0; p < total; ++p) {
    Point& point = points[p];
    point.index = p;
    point.value_index.assign(spec.axes.size(), 0);
    std::size_t rest = p;
    for (std::size_t a = spec.axes.size(); a-- > 0;) {  // last axis varies fastest
      point.value_index[a] = rest % spec.axes[a].values.size();
      rest /= spec.axes[a].values.size();
    }
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const SweepValue& v = spec.axes[a].values[point.value_index[a]];
      point.folder += (a ? "_" : "") + spec.axes[a].alias + v.label;
      point.sets.push_back(spec.axes[a].key + "=" + v.toml);
    }
    if (point.folder.empty()) point.folder = "point";
    if (!folders.insert(point.folder).second)
      fail("sweep", "two points share the folder name '" + point.folder + "'", "values with distinct labels");
    point.chain = p / chain_length;
    if (spec.continuation && p % chain_length != 0) point.previous = p - 1;
  }
  return points;
}

std::optional<std::size_t> continuation_source(const CampaignSpec& spec, const std::vector<Point>& points,
                                               std::size_t index, const std::vector<std::string>& flow_states) {
  std::optional<std::size_t> k = points.at(index).previous;
  if (spec.continue_from == ContinueFrom::previous) return k;
  // A lower point that arrested (shear_jammed, unyielded) would hand its arrest upward; the
  // run above restarts from the last configuration that flowed instead.
  while (k && flow_states.at(*k) != "flowing") k = points.at(*k).previous;
  return k;
}

std::string to_string(ContinueFrom c) { return c == ContinueFrom::previous ? "previous" : "last_flowing"; }

std::vector<std::string> point_overrides(const CampaignSpec& spec, const Point& point) {
  std::vector<std::string> all = spec.fixed;
  all.insert(all.end(), point.sets.begin(), point.sets.end());
  return all;
}

std::vector<config::Scene> validate_points(const CampaignSpec& spec, const std::vector<Point>& points) {
  std::string text;
  try {
    text = read_text(spec.base_scene);
  } catch (const CampaignError&) {
    fail("campaign.base", "cannot read '" + spec.base_scene + "'", "a readable scene file");
  }
  const std::string base_dir = fs::path(spec.base_scene).parent_path().string();
  std::vector<config::Scene> scenes;
  scenes.reserve(points.size());
  for (const auto& p : points) {
    try {
      scenes.push_back(simulation::scene_from_string(text, point_overrides(spec, p), base_dir));
    } catch (const config::SceneError& e) {
      throw CampaignError("campaign: point " + p.folder + ": " + e.what());
    }
  }
  return scenes;
}

std::string final_configuration_path(const std::string& run_dir) {
  return (fs::path(run_dir) / "final_configuration.dat").string();
}

std::string shell_quote(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string("_./=+-:,@%").find(c) != std::string::npos;
  });
  if (plain) return word;
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace jamflow::campaign
