// boundary_command: options -> validated search -> batches of probes through the campaign
// runner -> OUT/boundary.json (docs/boundary.md).
#include "jamflow/campaign/boundary.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "jamflow/campaign/boundary_search.hpp"
#include "jamflow/campaign/runner.hpp"
#include "jamflow/campaign/spec.hpp"
#include "jamflow/config/scene.hpp"
#include "jamflow/input_error.hpp"
#include "jamflow/io/atomic_file.hpp"
#include "jamflow/simulation/model_from_scene.hpp"

namespace jamflow::campaign {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& what) { throw InputError("boundary: " + what); }

/// One run: a stress and a seed, in OUT/probes/<stress>_seed<k>/.
struct Probe {
  double stress = 0.0;
  std::int64_t seed = 0;
  std::string folder;
  std::optional<std::size_t> source;   ///< the probe whose final configuration it starts from
  std::string state;                   ///< summary.json "state" once finished
  bool reused = false;                 ///< finished before this invocation
  std::optional<double> wall_seconds;  ///< the run's own, from its summary.json
};

/// Everything the search needs, validated before any probe runs.
struct Search {
  BoundaryOptions options;
  std::string scene_file, out_dir, probes_dir;
  std::vector<std::int64_t> seeds;
  SearchSettings settings;
  std::string base_scene;  ///< the resolved base scene (stress and seed fixed) that names this search
};

std::string toml_stress(double stress) {
  std::string t = stress_text(stress);
  if (t.find_first_of(".eE") == std::string::npos) t += ".0";  // a TOML float, as the key's type
  return t;
}

std::string stress_set(double stress) { return "shear.stress=" + toml_stress(stress); }
std::string seed_set(std::int64_t seed) { return "particles.seed=" + std::to_string(seed); }

std::string folder_of(double stress, std::int64_t seed) { return stress_text(stress) + "_seed" + std::to_string(seed); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad("cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The scene of a probe, validated; `what` names the option that chose the overrides.
config::Scene probe_scene(const Search& s, const std::string& text, std::vector<std::string> extra,
                          const std::string& what) {
  std::vector<std::string> sets = s.options.sets;
  sets.insert(sets.end(), extra.begin(), extra.end());
  try {
    return simulation::scene_from_string(text, sets, fs::path(s.scene_file).parent_path().string());
  } catch (const config::SceneError& e) {
    bad(what + e.what());
  }
}

void check_numbers(const BoundaryOptions& o) {
  if (o.out_dir.empty()) bad("--out: missing; allowed: a folder for boundary.json and probes/");
  if (std::isnan(o.from)) bad("--from: missing; allowed: the lowest stress to probe, > 0 (sigma0)");
  if (std::isnan(o.to)) bad("--to: missing; allowed: the highest stress to probe, > --from (sigma0)");
  if (!(std::isfinite(o.from) && o.from > 0.0))
    bad("--from " + stress_text(o.from) + ": not a positive stress; allowed: finite, > 0 (sigma0)");
  if (!(std::isfinite(o.to) && o.to > o.from))
    bad("--to " + stress_text(o.to) + ": not above --from " + stress_text(o.from) + "; allowed: finite, > --from");
  if (!(std::isfinite(o.ratio) && o.ratio > 1.0))
    bad("--ratio " + stress_text(o.ratio) + ": too small; allowed: > 1 (e.g. 1.5)");
  if (o.jobs < 1) bad("--jobs " + std::to_string(o.jobs) + ": too small; allowed: >= 1");
  if (o.ranks_per_job < 1) bad("--ranks-per-job " + std::to_string(o.ranks_per_job) + ": too small; allowed: >= 1");
  std::error_code ec;
  if (o.jamflow_executable.empty() || !fs::is_regular_file(o.jamflow_executable, ec))
    bad("engine '" + o.jamflow_executable + "': no such file; allowed: the path of jamflow");
}

std::vector<std::int64_t> seeds_of(const BoundaryOptions& o, const config::Scene& base) {
  if (o.seeds.empty()) return {static_cast<std::int64_t>(base.particles.seed)};
  std::vector<std::int64_t> seen;
  for (std::int64_t k : o.seeds) {
    if (k < 0) bad("--seeds " + std::to_string(k) + ": negative; allowed: integers >= 0");
    for (std::int64_t j : seen)
      if (j == k) bad("--seeds " + std::to_string(k) + ": given twice; allowed: distinct seeds");
    seen.push_back(k);
  }
  // Seeds only choose generated configurations; with a given one every seed runs the same.
  if (seen.size() > 1 && !base.particles.configuration.empty())
    bad("--seeds: " + std::to_string(seen.size()) + " seeds with particles.configuration = '" +
        base.particles.configuration +
        "' would run the same start each time; allowed: one seed, or a generated configuration");
  return seen;
}

/// Reads the base scene and validates every override a probe will get (user --set, both
/// ends, each seed), so that bad input stops the search before anything runs.
void check_scene(Search& s) {
  const std::string text = read_text(s.scene_file);
  // The base scene may leave shear.stress out: every probe sets it.
  const config::Scene base = probe_scene(s, text, {stress_set(1.0)}, "");
  if (base.shear.control != config::ShearControl::stress)
    bad("shear.control: \"" + config::to_string(base.shear.control) +
        "\"; allowed: \"stress\" (the boundaries are in imposed stress)");
  s.seeds = seeds_of(s.options, base);
  const BoundaryOptions& o = s.options;
  probe_scene(s, text, {stress_set(o.from)}, "--from " + stress_text(o.from) + ": ");
  probe_scene(s, text, {stress_set(o.to)}, "--to " + stress_text(o.to) + ": ");
  for (std::int64_t k : s.seeds)
    probe_scene(s, text, {seed_set(k), stress_set(1.0)}, "--seeds " + std::to_string(k) + ": ");
  s.base_scene = config::to_toml(probe_scene(s, text, {stress_set(1.0), seed_set(0)}, ""));
}

SearchSettings settings_of(const BoundaryOptions& o, Find find, std::size_t seeds) {
  if (o.max_runs < static_cast<int>(2 * seeds))
    bad("--max-runs " + std::to_string(o.max_runs) + ": below the " + std::to_string(2 * seeds) +
        " runs of the two ends; allowed: >= 2 x the number of seeds");
  SearchSettings settings;
  settings.from = o.from;
  settings.to = o.to;
  settings.ratio = o.ratio;
  settings.find = find;
  settings.max_stresses = static_cast<std::size_t>(o.max_runs) / seeds;  // all seeds of a stress run together
  return settings;
}

Search prepare(const BoundaryOptions& o) {
  check_numbers(o);
  const std::optional<Find> find = parse_find(o.find);
  if (!find) bad("--find " + o.find + ": unknown; allowed: yield, jam, both");
  Search s;
  s.options = o;
  s.scene_file = fs::absolute(o.scene_file).lexically_normal().string();
  s.out_dir = fs::absolute(o.out_dir).lexically_normal().string();
  s.probes_dir = (fs::path(s.out_dir) / "probes").string();
  check_scene(s);
  s.settings = settings_of(o, *find, s.seeds.size());
  return s;
}

/// Probe folders are reused by name, so an OUT that holds another scene's search (another
/// phi or F_A through --set, say) must not be mixed into this one.
void check_same_search(const Search& s) {
  const fs::path file = fs::path(s.out_dir) / "boundary.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  json j;
  try {
    j = json::parse(read_text(file.string()));
  } catch (const json::exception& e) {
    bad(file.string() + ": not a boundary.json (" + std::string(e.what()) + "); allowed: a new --out, or remove it");
  }
  if (j.value("base_scene", std::string()) != s.base_scene)
    bad("--out " + s.out_dir + ": holds the search of another scene (boundary.json base_scene differs from " +
        s.scene_file + " with these --set); allowed: the same scene and --set, or a new --out");
}

RunnerOptions runner_options(const Search& s, std::ostream& log) {
  RunnerOptions r;
  r.jamflow_executable = s.options.jamflow_executable;
  r.jobs = s.options.jobs;
  r.ranks_per_job = s.options.ranks_per_job;
  r.mpirun = s.options.mpirun;
  r.petsc_options = s.options.petsc_options;
  r.progress = &log;
  return r;
}

/// The probes as campaign points, for the runner: every probe of the search so far (the
/// finished ones are skipped by the runner's resume rule), each continuing from its source.
CampaignSpec probes_as_campaign(const Search& s) {
  CampaignSpec spec;
  spec.name = "boundary";
  spec.campaign_file = s.scene_file;
  spec.base_scene = s.scene_file;
  spec.out_dir = s.probes_dir;
  spec.fixed = s.options.sets;
  spec.continuation = s.options.continuation;
  spec.continue_from = ContinueFrom::previous;  // Point::previous names the source itself
  return spec;
}

std::vector<Point> probes_as_points(const std::vector<Probe>& probes) {
  std::vector<Point> points;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    Point p;
    p.index = p.chain = i;
    p.folder = probes[i].folder;
    p.sets = {stress_set(probes[i].stress), seed_set(probes[i].seed)};
    p.previous = probes[i].source;
    points.push_back(p);
  }
  return points;
}

/// The highest lower stress at which this seed flowed: its final configuration is a flowing
/// one, and the engine rescales its adapted kn to the new stress (docs/campaigns.md section 3).
std::optional<std::size_t> lower_flowing_probe(const std::vector<Probe>& probes, double stress, std::int64_t seed) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    const Probe& p = probes[i];
    if (p.seed != seed || p.stress >= stress || p.state != "flowing") continue;
    if (!best || p.stress > probes[*best].stress) best = i;
  }
  return best;
}

void add_probes(const Search& s, const std::vector<double>& stresses, std::vector<Probe>& probes) {
  const std::vector<Probe> finished = probes;  // sources come from earlier batches only
  for (double stress : stresses)
    for (std::int64_t seed : s.seeds) {
      Probe p;
      p.stress = stress;
      p.seed = seed;
      p.folder = folder_of(stress, seed);
      if (s.options.continuation) p.source = lower_flowing_probe(finished, stress, seed);
      probes.push_back(p);
    }
}

// --- reporting ---------------------------------------------------------------------------

json number_or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json boundary_json(const BoundaryResult& r, std::size_t seeds) {
  json j;
  j["status"] = to_string(r.status);
  j["interval"] = {number_or_null(r.lo), number_or_null(r.hi)};
  j["ratio"] = r.lo && r.hi ? json(*r.hi / *r.lo) : json(nullptr);
  j["stresses"] = r.stresses;
  j["seeds"] = seeds;
  j["runs"] = r.stresses.size() * seeds;
  return j;
}

/// Per-seed order violations: the majority can hide a seed whose own states are out of order.
std::vector<std::string> seed_inversions(const Search& s, const std::vector<Probe>& probes) {
  std::vector<std::string> out;
  if (s.seeds.size() < 2) return out;
  for (std::int64_t seed : s.seeds) {
    std::vector<std::pair<double, Side>> sides;
    for (const Probe& p : probes)
      if (p.seed == seed && parse_flow_state(p.state)) {
        StressVerdict v;
        v.add(*parse_flow_state(p.state));
        sides.emplace_back(p.stress, v.side());
      }
    for (auto& line : order_inversions(sides, "seed " + std::to_string(seed))) out.push_back(line);
  }
  return out;
}

std::vector<std::string> anomalies_of(const Search& s, const SearchPlan& plan, const std::vector<Probe>& probes) {
  std::vector<std::string> all = plan.anomalies;
  for (auto& line : seed_inversions(s, probes)) all.push_back(line);
  return all;
}

json probes_json(const std::vector<Probe>& probes) {
  json list = json::array();
  for (const Probe& p : probes) {
    json j;
    j["stress"] = p.stress;
    j["seed"] = p.seed;
    j["folder"] = (fs::path("probes") / p.folder).string();
    j["state"] = p.state.empty() ? json(nullptr) : json(p.state);
    j["continued_from"] = p.source ? json((fs::path("probes") / probes[*p.source].folder).string()) : json(nullptr);
    j["reused"] = p.reused;
    j["wall_seconds"] = number_or_null(p.wall_seconds);
    list.push_back(j);
  }
  return list;
}

json stresses_json(const std::vector<Probe>& probes, const std::map<double, StressVerdict>& known) {
  json list = json::array();
  for (const auto& [stress, v] : known) {
    json states = json::object();
    for (const Probe& p : probes)
      if (p.stress == stress) states[std::to_string(p.seed)] = p.state;
    list.push_back({{"stress", stress},
                    {"flows", v.flows()},
                    {"side", to_string(v.side())},
                    {"unanimous", v.unanimous()},
                    {"states", states}});
  }
  return list;
}

struct Progress {
  std::string status;                 ///< running, done, failed
  std::vector<std::string> failures;  ///< "folder: why" of failed probes
  std::size_t launched = 0;           ///< probes run (not reused) in this invocation
};

void write_report(const Search& s, const SearchPlan& plan, const std::vector<Probe>& probes,
                  const std::map<double, StressVerdict>& known, const Progress& progress) {
  const BoundaryOptions& o = s.options;
  json j;
  j["status"] = progress.status;
  j["scene"] = s.scene_file;
  j["sets"] = o.sets;
  j["find"] = to_string(s.settings.find);
  j["from"] = o.from;
  j["to"] = o.to;
  j["ratio"] = o.ratio;
  j["max_runs"] = o.max_runs;
  j["seeds"] = s.seeds;
  j["continuation"] = o.continuation;
  j["rule"] = "a stress flows when more than half of its seeds ended flowing";
  if (plan.yield) j["yield"] = boundary_json(*plan.yield, s.seeds.size());
  if (plan.jam) j["jam"] = boundary_json(*plan.jam, s.seeds.size());
  j["runs"] = probes.size();
  j["runs_this_invocation"] = progress.launched;
  const std::vector<std::string> anomalies = anomalies_of(s, plan, probes);
  j["monotone"] = anomalies.empty();
  j["anomalies"] = anomalies;
  j["failures"] = progress.failures;
  j["stresses"] = stresses_json(probes, known);
  j["probes"] = probes_json(probes);
  j["base_scene"] = s.base_scene;
  io::write_file_atomically((fs::path(s.out_dir) / "boundary.json").string(), j.dump(2) + "\n");
}

std::string duration(double seconds) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.1f s", seconds);
  return buf;
}

std::string probe_line(const std::vector<Probe>& probes, const Probe& p) {
  std::string line = "boundary: probe " + stress_text(p.stress) + " seed " + std::to_string(p.seed) + ": " +
                     (p.state.empty() ? "failed" : p.state);
  line += p.reused ? " (reused)" : p.wall_seconds ? " (ran, " + duration(*p.wall_seconds) + ")" : " (ran)";
  if (p.source) line += " from " + probes[*p.source].folder;
  return line;
}

std::string interval_text(const BoundaryResult& r) {
  return "[" + (r.lo ? stress_text(*r.lo) : "-") + ", " + (r.hi ? stress_text(*r.hi) : "-") + "]";
}

std::string result_line(const std::string& name, const BoundaryResult& r, const Search& s) {
  const std::size_t n = s.seeds.size();
  const std::string runs = "; " + std::to_string(r.stresses.size()) + " stresses x " + std::to_string(n) +
                           (n == 1 ? " seed" : " seeds") + " = " + std::to_string(r.stresses.size() * n) + " runs)";
  const std::string ratio = r.lo && r.hi ? "ratio " + stress_text(std::round(*r.hi / *r.lo * 1000) / 1000) : "";
  switch (r.status) {
    case BoundaryStatus::converged: return "boundary: " + name + " stress in " + interval_text(r) + " (" + ratio + runs;
    case BoundaryStatus::below_range:
      return "boundary: " + name + " stress below --from " + stress_text(s.options.from) + " (" + runs.substr(2);
    case BoundaryStatus::above_range:
      return "boundary: " + name + " stress above --to " + stress_text(s.options.to) + " (" + runs.substr(2);
    case BoundaryStatus::no_flowing_window:
      return "boundary: " + name + " stress in " + interval_text(r) + ", no stress flowed between (" + ratio + runs;
    case BoundaryStatus::budget:
      return "boundary: " + name + " stress in " + interval_text(r) + " (" + ratio + ", --max-runs reached" + runs;
    default: return "boundary: " + name + " stress: search not finished " + interval_text(r);
  }
}

void print_results(const Search& s, const SearchPlan& plan, const std::vector<Probe>& probes, const Progress& progress,
                   std::ostream& out) {
  if (plan.yield) out << result_line("yield", *plan.yield, s) << '\n';
  if (plan.jam) out << result_line("jam", *plan.jam, s) << '\n';
  for (const auto& a : anomalies_of(s, plan, probes)) out << "boundary: not monotone: " << a << '\n';
  out << "boundary: " << probes.size() << " runs (" << progress.launched << " new); "
      << (fs::path(s.out_dir) / "boundary.json").string() << std::endl;
}

/// The engine's wall time of a finished run. Read from the run folder, not from the runner's
/// status file: that lists only the probes of the current invocation's batches, so a
/// resumed search would lose the times of probes it has not yet replayed.
std::optional<double> summary_wall_seconds(const Search& s, const Probe& p) {
  std::ifstream in(fs::path(s.probes_dir) / p.folder / "summary.json");
  try {
    const json j = json::parse(in);
    if (j.contains("wall_seconds") && j["wall_seconds"].is_number()) return j["wall_seconds"].get<double>();
  } catch (const json::exception&) {
    // No time then; the state, which decides the search, is the runner's to read.
  }
  return std::nullopt;
}

/// Runs the probes that have not finished (all of `probes`, the finished ones skipped by the
/// runner), then records each new probe's outcome; returns the failures ("folder: why").
std::vector<std::string> run_batch(const Search& s, std::vector<Probe>& probes, std::size_t first,
                                   std::ostream& runner_log, Progress& progress) {
  const CampaignSpec spec = probes_as_campaign(s);
  const std::vector<Point> points = probes_as_points(probes);
  const std::vector<config::Scene> scenes = validate_points(spec, points);
  const RunReport report = run_points(spec, points, scenes, runner_options(s, runner_log));
  std::vector<std::string> failures;
  for (std::size_t i = first; i < probes.size(); ++i) {
    const PointStatus& st = report.points.at(i);
    Probe& p = probes[i];
    p.reused = st.attempts == 0;
    p.wall_seconds = summary_wall_seconds(s, p);
    progress.launched += p.reused ? 0 : 1;
    if (st.state != PointState::finished)
      failures.push_back(p.folder + ": " + (st.message.empty() ? to_string(st.state) : st.message));
    else if (!parse_flow_state(st.flow_state))
      failures.push_back(p.folder + ": summary.json state '" + st.flow_state +
                         "' is not flowing, unyielded or shear_jammed");
    else
      p.state = st.flow_state;
  }
  return failures;
}

int search(const Search& s, std::ostream& out, std::ostream& err) {
  io::ensure_directory(s.probes_dir);
  std::ofstream runner_log((fs::path(s.out_dir) / "runner.log").string(), std::ios::app);
  std::vector<Probe> probes;
  std::map<double, StressVerdict> known;
  Progress progress;
  progress.status = "running";
  while (true) {
    const SearchPlan plan = plan_search(s.settings, known);
    if (plan.next.empty()) {
      progress.status = "done";
      write_report(s, plan, probes, known, progress);
      if (!s.options.quiet) print_results(s, plan, probes, progress, out);
      return 0;
    }
    write_report(s, plan, probes, known, progress);
    const std::size_t first = probes.size();
    add_probes(s, plan.next, probes);
    progress.failures = run_batch(s, probes, first, runner_log, progress);
    for (std::size_t i = first; i < probes.size() && !s.options.quiet; ++i)
      out << probe_line(probes, probes[i]) << '\n';
    out.flush();
    if (!progress.failures.empty()) {
      progress.status = "failed";
      write_report(s, plan, probes, known, progress);
      for (const auto& f : progress.failures) err << "boundary: probe " << f << '\n';
      return 3;
    }
    for (std::size_t i = first; i < probes.size(); ++i) known[probes[i].stress].add(*parse_flow_state(probes[i].state));
  }
}

}  // namespace

int boundary_command(const BoundaryOptions& o) {
  std::ostream& out = o.out ? *o.out : std::cout;
  std::ostream& err = o.err ? *o.err : std::cerr;
  try {
    const Search s = prepare(o);
    check_same_search(s);
    return search(s, out, err);
  } catch (const InputError& e) {
    err << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    err << "boundary: " << e.what() << '\n';
    return 3;
  }
}

}  // namespace jamflow::campaign
