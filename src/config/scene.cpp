// Scene files: TOML -> typed Scene, with every key checked at the edge (design/anchors.md,
// principle 5: "typed configuration at the edge"). The table of fields below is the single
// place where a key's section, name, type, allowed range and storage are declared for config's
// own sections; the sections a parse is handed (SceneSchema: the force kinds', declared in
// pairs and passed down by simulation) join the table as fields of Scene::declared. Parsing,
// to_toml, to_json and scene_keys() are all driven by it.
#include "jamflow/config/scene.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <type_traits>
#include <utility>

#include <toml++/toml.h>

#include "jamflow/config/one_line.hpp"
#include "range.hpp"

namespace jamflow::config {
namespace fs = std::filesystem;
using detail::Range;

// ----------------------------------------------------------------------------------------
// Enum names
// ----------------------------------------------------------------------------------------
namespace {

template <class E>
struct Choices;
template <>
struct Choices<LubricationModel> {
  static constexpr std::array<std::pair<LubricationModel, const char*>, 3> list{
      {{LubricationModel::tangential, "tangential"},
       {LubricationModel::normal, "normal"},
       {LubricationModel::none, "none"}}};
};
template <>
struct Choices<RotationalStresslet> {
  static constexpr std::array<std::pair<RotationalStresslet, const char*>, 2> list{
      {{RotationalStresslet::jeffrey, "jeffrey"}, {RotationalStresslet::lfdem, "lfdem"}}};
};
template <>
struct Choices<ShearControl> {
  static constexpr std::array<std::pair<ShearControl, const char*>, 2> list{
      {{ShearControl::stress, "stress"}, {ShearControl::rate, "rate"}}};
};
template <>
struct Choices<IntegratorMethod> {
  static constexpr std::array<std::pair<IntegratorMethod, const char*>, 2> list{
      {{IntegratorMethod::heun, "heun"}, {IntegratorMethod::euler, "euler"}}};
};
template <>
struct Choices<Preconditioner> {
  static constexpr std::array<std::pair<Preconditioner, const char*>, 2> list{
      {{Preconditioner::pbjacobi, "pbjacobi"}, {Preconditioner::icc, "icc"}}};
};

template <>
struct Choices<Balance> {
  static constexpr std::array<std::pair<Balance, const char*>, 2> list{
      {{Balance::particles, "particles"}, {Balance::time, "time"}}};
};

template <class E>
std::string name_of(E v) {
  for (const auto& [value, name] : Choices<E>::list)
    if (value == v) return name;
  return "?";
}

}  // namespace

std::string to_string(LubricationModel v) { return name_of(v); }
std::string to_string(RotationalStresslet v) { return name_of(v); }
std::string to_string(ShearControl v) { return name_of(v); }
std::string to_string(IntegratorMethod v) { return name_of(v); }
std::string to_string(Preconditioner v) { return name_of(v); }
std::string to_string(Balance v) { return name_of(v); }

namespace {

// ----------------------------------------------------------------------------------------
// Messages and value formatting
// ----------------------------------------------------------------------------------------

[[noreturn]] void fail(const std::string& key, const std::string& problem, const std::string& allowed) {
  throw SceneError(one_line("scene: " + key + ": " + problem + "; allowed: " + allowed));
}

/// A string as a one-line TOML basic string (JSON's escapes are a subset of TOML's).
/// Invalid UTF-8 (refused at the edge, see apply_override) is replaced rather than thrown
/// over: a message about a bad value must not fail itself.
std::string quoted(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// TOML text is UTF-8; a scene file is checked by the TOML parser, an override's bare string
/// is not. nlohmann's strict dump is the UTF-8 check at hand.
bool valid_utf8(const std::string& s) {
  try {
    (void)nlohmann::json(s).dump();
    return true;
  } catch (const nlohmann::json::type_error&) {
    return false;
  }
}

/// Shortest text that reads back as the same double, always a TOML float ("5.0", "1e-08").
std::string format_float(double x) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), x);
  std::string text(buffer.data(), result.ptr);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // 'n': inf, nan
  return text;
}

/// TOML's own type names (toml++ says "floating-point" and "date-time").
std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::date: return "local date";
    case toml::node_type::time: return "local time";
    case toml::node_type::date_time: return "date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

/// "float 2.5", "string \"abc\"", "table": what was found where something else was expected.
std::string describe(const toml::node& node) {
  std::ostringstream os;
  os << type_name(node);
  if (auto s = node.value_exact<std::string>())
    os << ' ' << quoted(*s);
  else if (node.is_floating_point())
    os << ' ' << format_float(node.as_floating_point()->get());
  else if (node.is_integer())
    os << ' ' << node.as_integer()->get();
  else if (node.is_boolean())
    os << ' ' << (node.as_boolean()->get() ? "true" : "false");
  return os.str();
}

template <class E>
std::string choices_text() {
  std::string out;
  for (const auto& [value, name] : Choices<E>::list) {
    (void)value;
    out += (out.empty() ? "" : ", ") + quoted(name);
  }
  return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitution});
    }
  }
  return row[b.size()];
}

/// The closest candidate, if it is close enough to be a plausible typo.
std::optional<std::string> closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  const std::size_t tolerance = std::max<std::size_t>(2, word.size() / 3);
  if (best && best_distance <= tolerance) return best;
  return std::nullopt;
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// ----------------------------------------------------------------------------------------
// The field table
// ----------------------------------------------------------------------------------------

struct Field {
  KeyDescription doc;
  std::function<void(const toml::node&, Scene&)> read;
  /// The value as TOML text; nullopt for an absent optional value.
  std::function<std::optional<std::string>(const Scene&)> toml_text;
  std::function<nlohmann::json(const Scene&)> json;
  std::string name() const { return doc.section + "." + doc.key; }
};

double read_float(const toml::node& node, const std::string& name, const Range& range, const std::string& hint) {
  double x = 0.0;
  if (node.is_floating_point())
    x = node.as_floating_point()->get();
  else if (node.is_integer())
    x = static_cast<double>(node.as_integer()->get());
  else
    fail(name, "expected a float, got " + describe(node), range.text());
  if (!range.contains(x)) fail(name, format_float(x) + " is out of range" + hint, range.text());
  return x;
}

template <class I>
I read_integer(const toml::node& node, const std::string& name, const Range& range) {
  if (!node.is_integer()) fail(name, "expected an integer, got " + describe(node), range.text());
  const std::int64_t v = node.as_integer()->get();
  const bool representable =
      v < 0 ? std::is_signed_v<I> && v >= static_cast<std::int64_t>(std::numeric_limits<I>::min())
            : static_cast<std::uint64_t>(v) <= static_cast<std::uint64_t>(std::numeric_limits<I>::max());
  if (!representable || !range.contains(static_cast<double>(v)))
    fail(name, std::to_string(v) + " is out of range", range.text());
  return static_cast<I>(v);
}

std::string read_string(const toml::node& node, const std::string& name, const std::string& allowed) {
  if (auto s = node.value_exact<std::string>()) return *s;
  fail(name, "expected a string, got " + describe(node), allowed);
}

/// Declares the keys of one section; `Sec` is the nested struct, `member` the field in it.
template <class Sec>
class SectionFields {
 public:
  SectionFields(std::vector<Field>& out, std::string section, Sec Scene::*sec)
      : out_(out), section_(std::move(section)), sec_(sec) {}

  SectionFields& real(const char* key, double Sec::*member, const char* allowed, std::string hint = {}) {
    const Range range(allowed);
    const std::string name = section_ + "." + key;
    auto sec = sec_;
    add(
        key, "float", allowed,
        [=](const toml::node& n, Scene& s) { (s.*sec).*member = read_float(n, name, range, hint); },
        [=](const Scene& s) { return std::optional<std::string>(format_float((s.*sec).*member)); },
        [=](const Scene& s) { return nlohmann::json((s.*sec).*member); });
    return *this;
  }

  SectionFields& optional_real(const char* key, std::optional<double> Sec::*member, const char* allowed) {
    const Range range(allowed);
    const std::string name = section_ + "." + key;
    auto sec = sec_;
    add(
        key, "float", allowed,
        [=](const toml::node& n, Scene& s) { (s.*sec).*member = read_float(n, name, range, {}); },
        [=](const Scene& s) -> std::optional<std::string> {
          const auto& v = (s.*sec).*member;
          if (!v) return std::nullopt;
          return format_float(*v);
        },
        [=](const Scene& s) {
          const auto& v = (s.*sec).*member;
          return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
        });
    return *this;
  }

  template <class I>
  SectionFields& integer(const char* key, I Sec::*member, const char* allowed) {
    const Range range(allowed);
    const std::string name = section_ + "." + key;
    auto sec = sec_;
    add(
        key, "integer", allowed,
        [=](const toml::node& n, Scene& s) { (s.*sec).*member = read_integer<I>(n, name, range); },
        [=](const Scene& s) { return std::optional<std::string>(std::to_string((s.*sec).*member)); },
        [=](const Scene& s) { return nlohmann::json((s.*sec).*member); });
    return *this;
  }

  SectionFields& boolean(const char* key, bool Sec::*member) {
    const std::string name = section_ + "." + key;
    const std::string allowed = "true, false";
    auto sec = sec_;
    add(
        key, "boolean", allowed,
        [=](const toml::node& n, Scene& s) {
          if (!n.is_boolean()) fail(name, "expected a boolean, got " + describe(n), allowed);
          (s.*sec).*member = n.as_boolean()->get();
        },
        [=](const Scene& s) { return std::optional<std::string>((s.*sec).*member ? "true" : "false"); },
        [=](const Scene& s) { return nlohmann::json((s.*sec).*member); });
    return *this;
  }

  SectionFields& text(const char* key, std::string Sec::*member, const char* allowed) {
    const std::string name = section_ + "." + key;
    const std::string allowed_text = allowed;
    auto sec = sec_;
    add(
        key, "string", allowed,
        [=](const toml::node& n, Scene& s) { (s.*sec).*member = read_string(n, name, allowed_text); },
        [=](const Scene& s) { return std::optional<std::string>(quoted((s.*sec).*member)); },
        [=](const Scene& s) { return nlohmann::json((s.*sec).*member); });
    return *this;
  }

  template <class E>
  SectionFields& choice(const char* key, E Sec::*member) {
    const std::string name = section_ + "." + key;
    const std::string allowed = choices_text<E>();
    auto sec = sec_;
    add(
        key, "string", allowed,
        [=](const toml::node& n, Scene& s) {
          const std::string word = read_string(n, name, allowed);
          for (const auto& [value, choice_name] : Choices<E>::list)
            if (word == choice_name) {
              (s.*sec).*member = value;
              return;
            }
          fail(name, quoted(word) + " is not one of the choices", allowed);
        },
        [=](const Scene& s) { return std::optional<std::string>(quoted(name_of((s.*sec).*member))); },
        [=](const Scene& s) { return nlohmann::json(name_of((s.*sec).*member)); });
    return *this;
  }

 private:
  template <class Read, class Text, class Json>
  void add(const char* key, const char* type, const std::string& allowed, Read read, Text text, Json json) {
    Field f;
    f.doc = KeyDescription{section_, key, type, {}, allowed, {}};
    f.read = read;
    f.toml_text = text;
    f.json = json;
    f.doc.default_value = f.toml_text(Scene{}).value_or("none");
    out_.push_back(std::move(f));
  }

  std::vector<Field>& out_;
  std::string section_;
  Sec Scene::*sec_;
};

template <class Sec>
SectionFields<Sec> section(std::vector<Field>& out, const char* name, Sec Scene::*sec) {
  return SectionFields<Sec>(out, name, sec);
}

const char* const kConfigurationAllowed = "\"\" (generate) or an existing file";

// Ranges and defaults: docs/scene-keys.md (the specification; a unit test compares).
std::vector<Field> make_fields() {
  using S = Scene;
  std::vector<Field> f;
  section(f, "particles", &S::particles)
      .integer("count", &S::Particles::count, "[2, 1000000]")
      // 0.64: random close packing of this bidisperse mixture, roughly (the brief's bound).
      .real("volume_fraction", &S::Particles::volume_fraction, "(0, 0.64]", " (0.64 is about random close packing)")
      .real("size_ratio", &S::Particles::size_ratio, "[1, 4]")
      .real("small_volume_share", &S::Particles::small_volume_share, "(0, 1)")
      .integer("seed", &S::Particles::seed, ">= 0")
      .text("configuration", &S::Particles::configuration, kConfigurationAllowed);
  section(f, "lubrication", &S::lubrication)
      .choice("model", &S::Lubrication::model)
      .real("regularisation", &S::Lubrication::regularisation, "(0, 0.1]")
      // The log(1/h) resistances change sign at h = 1 (docs/method.md section 2.1), so the
      // cut-off stays below 1.
      .real("max_gap", &S::Lubrication::max_gap, "(0, 1)", " (the log(1/h) lubrication terms change sign at h = 1)")
      .real("drag", &S::Lubrication::drag, "(0, 10]")
      .choice("rotational_stresslet", &S::Lubrication::rotational_stresslet);
  section(f, "shear", &S::shear)
      .choice("control", &S::Shear::control)
      .optional_real("stress", &S::Shear::stress, "nonzero, [-1e6, 1e6]")
      .optional_real("rate", &S::Shear::rate, "nonzero, [-1e6, 1e6]")
      .real("strain", &S::Shear::strain, "(0, 1e6]");
  section(f, "integrator", &S::integrator)
      .choice("method", &S::Integrator::method)
      .real("disp_max", &S::Integrator::disp_max, "(0, 0.1]")
      .real("error_tol", &S::Integrator::error_tol, "[0, 0.1]")
      .real("initial_dt", &S::Integrator::initial_dt, "(0, 1]")
      .real("max_dt", &S::Integrator::max_dt, "(0, 1e6]")
      .boolean("implicit_contacts", &S::Integrator::implicit_contacts);
  section(f, "neighbour", &S::neighbour)
      .real("skin", &S::Neighbour::skin, "(0, 2]")
      .real("matrix_margin", &S::Neighbour::matrix_margin, "(0, 2]");
  section(f, "decomposition", &S::decomposition)
      .real("repartition_threshold", &S::Decomposition::repartition_threshold, "[1, 100]")
      .choice("balance", &S::Decomposition::balance)
      .integer("balance_interval", &S::Decomposition::balance_interval, "[1, 1000000000]")
      .real("balance_threshold", &S::Decomposition::balance_threshold, "[1, 10]");
  section(f, "output", &S::output)
      .real("data_interval", &S::Output::data_interval, "(0, 1e6]")
      .real("snapshot_interval", &S::Output::snapshot_interval, ">= 0")
      .real("checkpoint_interval", &S::Output::checkpoint_interval, ">= 0")
      .real("checkpoint_wall_seconds", &S::Output::checkpoint_wall_seconds, ">= 0");
  section(f, "statistics", &S::statistics)
      .real("transient", &S::Statistics::transient, "[0, 0.95]")
      .integer("blocks", &S::Statistics::blocks, "[2, 1000]")
      .real("target_error", &S::Statistics::target_error, "[0, 1]")
      .real("min_strain", &S::Statistics::min_strain, "[0, 1e6]");
  section(f, "state", &S::state)
      .real("rest_rate_fraction", &S::State::rest_rate_fraction, "(0, 1)")
      .real("rest_strain", &S::State::rest_strain, "> 0")
      .real("rest_time", &S::State::rest_time, "> 0")
      .real("jam_stress", &S::State::jam_stress, ">= 0")
      .real("max_time", &S::State::max_time, "> 0")
      .real("saturation_ratio", &S::State::saturation_ratio, "[0, 1)")
      .real("min_rest_time", &S::State::min_rest_time, ">= 0")
      .real("creep_ratio", &S::State::creep_ratio, "[0, 1)")
      .integer("creep_intervals", &S::State::creep_intervals, "[3, 100]")
      .real("creep_min_interval", &S::State::creep_min_interval, "> 0");
  section(f, "run", &S::run).real("wall_limit", &S::Run::wall_limit, ">= 0").boolean("quiet", &S::Run::quiet);
  section(f, "solver", &S::solver)
      .real("ksp_rtol", &S::Solver::ksp_rtol, "(0, 1)")
      .integer("ksp_max_it", &S::Solver::ksp_max_it, "[1, 2147483647]")
      .integer("guess_depth", &S::Solver::guess_depth, "[1, 8]")
      .integer("pc_lag", &S::Solver::pc_lag, "[1, 1000]")
      .real("overlap", &S::Solver::overlap, "[0, 4]")
      .choice("preconditioner", &S::Solver::preconditioner)
      .text("petsc_options", &S::Solver::petsc_options, "any string");
  return f;
}

/// Largest integer magnitude a declared integer may take: every one up to it is exact in the
/// double that Scene::declared holds.
constexpr std::int64_t kLargestExactInteger = std::int64_t{1} << 53;

/// A key of a declared section: its value lives in Scene::declared, keyed "section.key" (a
/// boolean as 0 or 1, an integer exactly, a choice as the index of its name).
Field declared_field(const std::string& section, const DeclaredKey& k) {
  using T = DeclaredKey::Type;
  const std::string name = section + "." + k.key;
  auto value = [name, d = k.default_value](const Scene& s) {
    const auto it = s.declared.values.find(name);
    return it == s.declared.values.end() ? d : it->second;
  };
  auto schema_error = [&](const std::string& problem) {
    return std::logic_error("scene schema: " + name + ": " + problem);
  };
  Field f;
  switch (k.type) {
    case T::boolean: {
      const std::string allowed = "true, false";
      f.doc = KeyDescription{section, k.key, "boolean", k.default_value != 0.0 ? "true" : "false", allowed, k.meaning};
      f.read = [name, allowed](const toml::node& n, Scene& s) {
        if (!n.is_boolean()) fail(name, "expected a boolean, got " + describe(n), allowed);
        s.declared.values[name] = n.as_boolean()->get() ? 1.0 : 0.0;
      };
      f.toml_text = [value](const Scene& s) { return std::optional<std::string>(value(s) != 0.0 ? "true" : "false"); };
      f.json = [value](const Scene& s) { return nlohmann::json(value(s) != 0.0); };
      break;
    }
    case T::real: {
      const Range range(k.allowed);  // std::invalid_argument for a range config cannot read
      if (!range.contains(k.default_value))
        throw schema_error("default " + format_float(k.default_value) + " is outside " + k.allowed);
      f.doc = KeyDescription{section, k.key, "float", format_float(k.default_value), k.allowed, k.meaning};
      f.read = [name, range](const toml::node& n, Scene& s) {
        s.declared.values[name] = read_float(n, name, range, {});
      };
      f.toml_text = [value](const Scene& s) { return std::optional<std::string>(format_float(value(s))); };
      f.json = [value](const Scene& s) { return nlohmann::json(value(s)); };
      break;
    }
    case T::integer: {
      const Range range(k.allowed);
      const double d = k.default_value;
      if (!range.contains(d) || d != std::trunc(d) || std::abs(d) > static_cast<double>(kLargestExactInteger))
        throw schema_error("default " + format_float(d) + " is not an integer in " + k.allowed);
      auto text = [](double v) { return std::to_string(static_cast<std::int64_t>(v)); };
      f.doc = KeyDescription{section, k.key, "integer", text(d), k.allowed, k.meaning};
      f.read = [name, range](const toml::node& n, Scene& s) {
        const std::int64_t v = read_integer<std::int64_t>(n, name, range);
        if (v > kLargestExactInteger || v < -kLargestExactInteger)
          fail(name, std::to_string(v) + " is out of range", range.text());
        s.declared.values[name] = static_cast<double>(v);
      };
      f.toml_text = [value, text](const Scene& s) { return std::optional<std::string>(text(value(s))); };
      f.json = [value](const Scene& s) { return nlohmann::json(static_cast<std::int64_t>(value(s))); };
      break;
    }
    case T::choice: {
      const std::vector<std::string> choices = k.choices;
      std::string allowed;
      for (const auto& c : choices) allowed += (allowed.empty() ? "" : ", ") + quoted(c);
      const double d = k.default_value;
      if (choices.empty() || d != std::trunc(d) || d < 0.0 || d >= static_cast<double>(choices.size()))
        throw schema_error("default index " + format_float(d) + " is not one of " + std::to_string(choices.size()) +
                           " choices");
      // An index outside the list (a Scene edited by hand) reads as "?", as config's own enums do.
      auto word = [choices](double v) {
        return v >= 0.0 && v < static_cast<double>(choices.size()) ? choices[static_cast<std::size_t>(v)]
                                                                   : std::string("?");
      };
      f.doc = KeyDescription{section, k.key, "string", quoted(word(d)), allowed, k.meaning};
      f.read = [name, allowed, choices](const toml::node& n, Scene& s) {
        const std::string w = read_string(n, name, allowed);
        for (std::size_t i = 0; i < choices.size(); ++i)
          if (w == choices[i]) {
            s.declared.values[name] = static_cast<double>(i);
            return;
          }
        fail(name, quoted(w) + " is not one of the choices", allowed);
      };
      f.toml_text = [value, word](const Scene& s) { return std::optional<std::string>(quoted(word(value(s)))); };
      f.json = [value, word](const Scene& s) { return nlohmann::json(word(value(s))); };
      break;
    }
  }
  return f;
}

/// config's own keys, with the schema's sections after [particles] (docs/scene-keys.md order:
/// [contact], [repulsion], [attraction] are the force kinds').
std::vector<Field> fields(const SceneSchema& schema) {
  static const std::vector<Field> own = make_fields();
  std::vector<Field> declared;
  for (const auto& sec : schema) {
    for (const auto& f : own)
      if (f.doc.section == sec.name) throw std::logic_error("scene schema: section [" + sec.name + "] is config's own");
    for (const auto& k : sec.keys) declared.push_back(declared_field(sec.name, k));
  }
  std::vector<Field> out;
  auto after = own.begin();
  while (after != own.end() && after->doc.section != "particles") ++after;
  while (after != own.end() && after->doc.section == "particles") ++after;
  out.insert(out.end(), own.begin(), after);
  out.insert(out.end(), declared.begin(), declared.end());
  out.insert(out.end(), after, own.end());
  return out;
}

using Fields = std::vector<Field>;

std::vector<std::string> section_names(const Fields& table) {
  std::vector<std::string> names;
  for (const auto& f : table)
    if (std::find(names.begin(), names.end(), f.doc.section) == names.end()) names.push_back(f.doc.section);
  return names;
}

std::vector<std::string> keys_of(const Fields& table, const std::string& section) {
  std::vector<std::string> keys;
  for (const auto& f : table)
    if (f.doc.section == section) keys.push_back(f.doc.key);
  return keys;
}

// ----------------------------------------------------------------------------------------
// Names: unknown sections and keys
// ----------------------------------------------------------------------------------------

void check_section_name(const Fields& table, const std::string& section) {
  const auto names = section_names(table);
  if (std::find(names.begin(), names.end(), section) != names.end()) return;
  std::string problem = "unknown section";
  if (auto guess = closest(section, names)) {
    problem += " (did you mean '" + *guess + "'?)";
  } else {
    for (const auto& f : table)  // a key written outside its section
      if (f.doc.key == section) {
        problem += " (did you mean '" + f.name() + "'?)";
        break;
      }
  }
  fail(section, problem, join(names));
}

void check_key_name(const Fields& table, const std::string& section, const std::string& key) {
  const auto keys = keys_of(table, section);
  if (std::find(keys.begin(), keys.end(), key) != keys.end()) return;
  std::string problem = "unknown key";
  if (auto guess = closest(key, keys)) {
    problem += " (did you mean '" + *guess + "'?)";
  } else {
    for (const auto& f : table)  // a key put in the wrong section
      if (f.doc.key == key) {
        problem += " (did you mean '" + f.name() + "'?)";
        break;
      }
  }
  fail(section + "." + key, problem, join(keys));
}

void check_names(const Fields& fields, const toml::table& root) {
  for (const auto& [section_key, node] : root) {
    const std::string section(section_key.str());
    check_section_name(fields, section);
    const toml::table* table = node.as_table();
    if (!table) fail(section, "expected a table, got " + describe(node), "a [" + section + "] table");
    for (const auto& [key, value] : *table) {
      (void)value;
      check_key_name(fields, section, std::string(key.str()));
    }
  }
}

// ----------------------------------------------------------------------------------------
// Overrides "section.key=value"
// ----------------------------------------------------------------------------------------

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

/// The value as TOML ("5" -> integer, "\"rate\"" -> string); text that is not one TOML value
/// (a bare word such as rate, or "-pc_type gamg") is taken as a string.
toml::table parse_override_value(const std::string& value) {
  try {
    toml::table parsed = toml::parse("v = " + value);
    if (parsed.size() == 1 && parsed.contains("v")) return parsed;
  } catch (const toml::parse_error&) {
  }
  toml::table as_string;
  as_string.insert("v", value);
  return as_string;
}

void apply_override(const Fields& fields, toml::table& root, const std::string& text) {
  const std::string form = "section.key=value";
  if (!valid_utf8(text)) fail("override", "not valid UTF-8 text", form);
  const std::string where = "override '" + text + "'";
  const auto eq = text.find('=');
  if (eq == std::string::npos) fail(where, "missing '='", form);
  const std::string path = trim(text.substr(0, eq));
  const auto dot = path.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == path.size() || path.find('.', dot + 1) != std::string::npos)
    fail(where, "the key must be written section.key", form);
  const std::string section = path.substr(0, dot);
  const std::string key = path.substr(dot + 1);
  check_section_name(fields, section);
  check_key_name(fields, section, key);

  if (!root.contains(section)) root.insert(section, toml::table{});
  toml::table* table = root.get(section)->as_table();
  if (!table) fail(section, "expected a table, got " + describe(*root.get(section)), "a [" + section + "] table");
  toml::table parsed = parse_override_value(trim(text.substr(eq + 1)));
  parsed.get("v")->visit([&](auto& v) { table->insert_or_assign(key, std::move(v)); });
}

// ----------------------------------------------------------------------------------------
// Checks that involve more than one key, and paths
// ----------------------------------------------------------------------------------------

void resolve_configuration(Scene& scene, const fs::path& base_dir) {
  std::string& configuration = scene.particles.configuration;
  if (configuration.empty()) return;
  fs::path p(configuration);
  if (p.is_relative()) p = base_dir / p;
  p = fs::absolute(p).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    fail("particles.configuration", "file '" + p.string() + "' does not exist", kConfigurationAllowed);
  configuration = p.string();
}

void check_cross_keys(const Scene& s) {
  const std::string signed_range = "nonzero, [-1e6, 1e6]";
  if (s.shear.control == ShearControl::stress && !s.shear.stress)
    fail("shear.stress", "required when shear.control = \"stress\"", signed_range);
  if (s.shear.control == ShearControl::rate && !s.shear.rate)
    fail("shear.rate", "required when shear.control = \"rate\"", signed_range);
  // The declared sections' own checks (simulation's: contact.stiffness = "stress" needs stress
  // control), in their place among config's.
  if (s.declared.schema)
    for (const auto& sec : *s.declared.schema)
      if (sec.check) sec.check(s);
  if (s.integrator.initial_dt > s.integrator.max_dt)
    fail("integrator.initial_dt",
         format_float(s.integrator.initial_dt) + " is above integrator.max_dt = " + format_float(s.integrator.max_dt),
         "(0, 1] and <= integrator.max_dt");
  if (s.neighbour.matrix_margin > s.neighbour.skin)
    fail("neighbour.matrix_margin",
         format_float(s.neighbour.matrix_margin) + " is above neighbour.skin = " + format_float(s.neighbour.skin),
         "(0, 2] and <= neighbour.skin");
  // The implicit share is the step's cap (docs/integrator.md, "Implicit contact springs"): Heun's
  // comes from its error estimate, so without one the springs would stay explicit; Euler's is
  // a growth cap and needs none.
  if (s.integrator.implicit_contacts && s.integrator.method == IntegratorMethod::heun &&
      !(s.integrator.error_tol > 0.0))
    fail("integrator.implicit_contacts", "true with integrator.method = \"heun\" needs integrator.error_tol > 0",
         "false, or true with the error-controlled Heun step or with Euler");
  if (s.solver.overlap > 0.0 && s.solver.preconditioner != Preconditioner::icc)
    fail("solver.overlap", format_float(s.solver.overlap) + " needs solver.preconditioner = \"icc\"",
         "0 with \"pbjacobi\", [0, 4] with \"icc\"");
}

Scene build_scene(toml::table& root, const std::vector<std::string>& overrides, const fs::path& base_dir,
                  const SceneSchema& schema) {
  const Fields table = fields(schema);
  check_names(table, root);
  for (const auto& o : overrides) apply_override(table, root, o);
  Scene scene;
  scene.declared.schema = std::make_shared<const SceneSchema>(schema);
  for (const auto& sec : schema)
    for (const auto& k : sec.keys) scene.declared.values[sec.name + "." + k.key] = k.default_value;
  for (const auto& f : table)
    if (const toml::node* node = root[f.doc.section][f.doc.key].node()) f.read(*node, scene);
  resolve_configuration(scene, base_dir);
  check_cross_keys(scene);
  return scene;
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

toml::table parse_toml(const std::string& text, const std::string& source_name) {
  try {
    return toml::parse(std::string_view(text), std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    const auto& begin = e.source().begin;
    throw SceneError("scene: " + source_name + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) +
                     ": " + one_line(std::string(e.description())));
  }
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw SceneError("scene: cannot read '" + path + "': is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError("scene: cannot read '" + path + "': " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError("scene: cannot read '" + path + "': read error");
  return text.str();
}

}  // namespace

// ----------------------------------------------------------------------------------------
// Public API
// ----------------------------------------------------------------------------------------

double Scene::Declared::at(const std::string& name) const {
  const auto it = values.find(name);
  if (it == values.end()) throw std::out_of_range("scene: no declared key '" + name + "'");
  return it->second;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides, const SceneSchema& schema) {
  toml::table root = parse_toml(read_file(path), path);
  fs::path base_dir = fs::path(path).parent_path();
  if (base_dir.empty()) base_dir = ".";
  return build_scene(root, overrides, base_dir, schema);
}

Scene scene_from_string(const std::string& toml_text, const std::vector<std::string>& overrides,
                        const std::string& base_dir, const SceneSchema& schema) {
  toml::table root = parse_toml(toml_text, "<string>");
  return build_scene(root, overrides, base_dir, schema);
}

namespace {
const SceneSchema& schema_of(const Scene& scene) {
  static const SceneSchema none;
  return scene.declared.schema ? *scene.declared.schema : none;
}
}  // namespace

std::string to_toml(const Scene& scene) {
  std::ostringstream os;
  os << "# jamflow scene, every key resolved (docs/scene-keys.md)\n";
  std::string current;
  for (const auto& f : fields(schema_of(scene))) {
    if (f.doc.section != current) {
      current = f.doc.section;
      os << "\n[" << current << "]\n";
    }
    if (auto value = f.toml_text(scene)) os << f.doc.key << " = " << *value << "\n";
  }
  return os.str();
}

nlohmann::json to_json(const Scene& scene) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& f : fields(schema_of(scene))) out[f.doc.section][f.doc.key] = f.json(scene);
  return out;
}

std::vector<std::string> petsc_options(const Scene& scene) {
  std::istringstream in(scene.solver.petsc_options);
  std::vector<std::string> tokens;
  for (std::string token; in >> token;) tokens.push_back(token);
  return tokens;
}

std::vector<KeyDescription> scene_keys(const SceneSchema& schema) {
  std::vector<KeyDescription> out;
  for (const auto& f : fields(schema)) out.push_back(f.doc);
  return out;
}

}  // namespace jamflow::config
