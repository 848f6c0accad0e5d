// Fuzz pass over every reader of user files (docs/testing.md, "Failure classes"): thousands
// of mutated scene, LF_DEM configuration, campaign, flow-table, fit.json, summary.json and
// rheology.csv texts, from committed files, fed to the parsers in-process. Each must be accepted, or
// refused with jamflow::InputError whose message is one line: never a crash, never another
// exception type (std::stod's std::invalid_argument, nlohmann's type_error, ...), never a
// hang. Fixed seed and fixed counts, so every run feeds the same inputs (a few seconds).
// JAMFLOW_FUZZ_SCALE=M (by hand, e.g. under the sanitizers: docs/testing.md, "Sanitizers")
// multiplies every count by M: the same inputs first, then (M - 1) times as many new ones.
//
// A failing input is written to the test's temporary directory and its path printed, so that
// it can be replayed by hand.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "jamflow/campaign/spec.hpp"
#include "jamflow/config/scene.hpp"
#include "jamflow/input_error.hpp"
#include "jamflow/model/commands.hpp"
#include "jamflow/model/fit_json.hpp"
#include "jamflow/model/flow_table.hpp"
#include "jamflow/particles/lfdem_format.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/statistics.hpp"

namespace jamflow {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = JAMFLOW_SOURCE_DIR;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  EXPECT_FALSE(s.str().empty()) << "seed file missing or empty: " << p;
  return s.str();
}

/// count times JAMFLOW_FUZZ_SCALE (an integer >= 1; unset: 1).
int scaled(int count) {
  const char* v = std::getenv("JAMFLOW_FUZZ_SCALE");
  if (v == nullptr || *v == '\0') return count;
  char* end = nullptr;
  const long m = std::strtol(v, &end, 10);
  if (*end != '\0' || m < 1 || m > 100000) {
    ADD_FAILURE() << "JAMFLOW_FUZZ_SCALE='" << v << "': expected an integer from 1 to 100000";
    return count;
  }
  return static_cast<int>(count * m);
}

// ------------------------------------------------------------------------------ mutations

/// Values that break naive number handling: overflow to infinity, NaN, signed zero, values
/// past the int64 and double ranges, denormals, hex, empty.
const std::vector<std::string> kHostileNumbers = {"1e308",
                                                  "-1e308",
                                                  "1e999",
                                                  "-1e999",
                                                  "nan",
                                                  "-nan",
                                                  "inf",
                                                  "-inf",
                                                  "0",
                                                  "-0",
                                                  "-1",
                                                  "1e-320",
                                                  "9223372036854775808",
                                                  "-9223372036854775809",
                                                  "18446744073709551616",
                                                  "0x10",
                                                  "",
                                                  "1.5.2",
                                                  "+",
                                                  "1e"};

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  /// One to three mutations of `text`, drawn from: byte flips, byte replacements,
  /// truncation, a number replaced by a hostile one, an empty line inserted, a line
  /// duplicated, deleted or swapped with another, junk inserted.
  std::string operator()(std::string text) {
    const int n = 1 + pick(3);
    for (int k = 0; k < n; ++k) text = mutate_once(std::move(text));
    return text;
  }

 private:
  std::mt19937_64 rng_;

  std::size_t pick(std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }

  static std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
  static std::string join(const std::vector<std::string>& lines) {
    std::string out;
    for (const auto& l : lines) out += l + "\n";
    return out;
  }

  /// [begin, end) of every number-like token (digits, sign, '.', 'e').
  static std::vector<std::pair<std::size_t, std::size_t>> numbers_in(const std::string& text) {
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    auto part = [](char c) {
      return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == '-' || c == '+';
    };
    for (std::size_t i = 0; i < text.size();) {
      if (std::isdigit(static_cast<unsigned char>(text[i]))) {
        std::size_t b = i;
        while (b > 0 && (text[b - 1] == '-' || text[b - 1] == '.')) --b;
        std::size_t e = i;
        while (e < text.size() && part(text[e])) ++e;
        spans.emplace_back(b, e);
        i = e;
      } else {
        ++i;
      }
    }
    return spans;
  }

  std::string mutate_once(std::string text) {
    switch (pick(9)) {
      case 0:  // flip one bit
        if (!text.empty()) text[pick(text.size())] ^= static_cast<char>(1u << pick(8));
        return text;
      case 1: {  // a byte replaced by a structural or odd character
        static const std::string odd = "\"'=[]{},.#\n\r\t\\ -+eE0\x7f\x01";
        if (!text.empty()) text[pick(text.size())] = odd[pick(odd.size())];
        return text;
      }
      case 2:  // truncated
        return text.substr(0, pick(text.size() + 1));
      case 3:
      case 4: {  // a number replaced by a hostile one (twice as likely: the main hazard)
        const auto spans = numbers_in(text);
        if (spans.empty()) return text;
        const auto [b, e] = spans[pick(spans.size())];
        return text.substr(0, b) + kHostileNumbers[pick(kHostileNumbers.size())] + text.substr(e);
      }
      case 5: {  // an empty line inserted
        auto lines = lines_of(text);
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(pick(lines.size() + 1)), "");
        return join(lines);
      }
      case 6: {  // a line duplicated
        auto lines = lines_of(text);
        if (lines.empty()) return text;
        const std::size_t k = pick(lines.size());
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(k), lines[k]);
        return join(lines);
      }
      case 7: {  // a line deleted, or two swapped
        auto lines = lines_of(text);
        if (lines.size() < 2) return text;
        const std::size_t a = pick(lines.size()), b = pick(lines.size());
        if (pick(2) == 0)
          lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(a));
        else
          std::swap(lines[a], lines[b]);
        return join(lines);
      }
      default: {  // junk inserted
        static const std::vector<std::string> junk = {",", ",,", " x ", "\"", "[", "{}", "# ", "\n\n", "=", "\xff\xfe"};
        const std::size_t at = pick(text.size() + 1);
        return text.substr(0, at) + junk[pick(junk.size())] + text.substr(at);
      }
    }
  }
};

// ------------------------------------------------------------------------------ the harness

/// What a reader did with one input.
struct Tally {
  int inputs = 0, accepted = 0, refused = 0;
  double slowest_s = 0.0;
};

/// Feeds `count` mutations of the seeds to `read` and requires a clean accept or a one-line
/// InputError each time. Stops at the first bad outcome, saving the input.
Tally fuzz(const std::string& name, const std::vector<std::string>& seeds, int count, std::uint64_t seed,
           const std::function<void(const std::string&)>& read) {
  Mutator mutate(seed);
  Tally t;
  for (int k = 0; k < count; ++k) {
    const std::string input = mutate(seeds[static_cast<std::size_t>(k) % seeds.size()]);
    std::string problem;
    const auto start = std::chrono::steady_clock::now();
    try {
      read(input);
      ++t.accepted;
    } catch (const InputError& e) {
      ++t.refused;
      const std::string what = e.what();
      if (what.empty() || what.find('\n') != std::string::npos) problem = "InputError not one line: " + what;
    } catch (const std::exception& e) {
      problem = std::string("escaped as ") + typeid(e).name() + ": " + e.what();
    } catch (...) {
      problem = "escaped as a non-std exception";
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    t.slowest_s = std::max(t.slowest_s, seconds);
    ++t.inputs;
    if (seconds > 2.0) problem = "took " + std::to_string(seconds) + " s (a hang in the making)";
    if (!problem.empty()) {
      const std::string saved = ::testing::TempDir() + "jamflow_fuzz_" + name + "_" + std::to_string(k);
      std::ofstream(saved, std::ios::binary) << input;
      ADD_FAILURE() << name << " input " << k << " (saved in " << saved << "): " << problem;
      break;
    }
  }
  std::cout << "fuzz " << name << ": " << t.inputs << " inputs, " << t.accepted << " accepted, " << t.refused
            << " refused, slowest " << t.slowest_s * 1e3 << " ms\n";
  return t;
}

/// A run of the harness is only a test if the mutations both pass and fail the reader:
/// all accepted would mean the mutations miss the reader, all refused that they never
/// reach past its first check.
void expect_both_outcomes(const Tally& t, int count) {
  EXPECT_EQ(t.inputs, count);
  EXPECT_GT(t.accepted, 0);
  EXPECT_GT(t.refused, 0);
}

// ------------------------------------------------------------------------------ readers

TEST(FuzzReaders, SceneFiles) {
  const fs::path fixtures = kSource / "tests" / "fixtures" / "scenes";
  const std::vector<std::string> seeds = {read_text(kSource / "scenes" / "default.toml"),
                                          read_text(kSource / "scenes" / "cohesive.toml"),
                                          read_text(kSource / "scenes" / "validation.toml"),
                                          read_text(fixtures / "with_configuration.toml")};
  const int count = scaled(4000);
  const Tally t = fuzz("scene", seeds, count, 17,
                       [&](const std::string& text) { simulation::scene_from_string(text, {}, fixtures.string()); });
  expect_both_outcomes(t, count);
}

TEST(FuzzReaders, SceneOverrides) {
  // --set values are parsed as TOML too, alone: mutate whole override lists.
  const std::string text = read_text(kSource / "scenes" / "default.toml");
  const std::vector<std::string> seeds = {"shear.stress=5\nparticles.count=200\ncontact.kn=1e4\n",
                                          "shear.control=rate\nshear.rate=0.5\nsolver.petsc_options=-ksp_type cg\n",
                                          "particles.volume_fraction=0.5\nattraction.contact_force=0.3\n"};
  const int count = scaled(2000);
  const Tally t = fuzz("override", seeds, count, 18, [&](const std::string& list) {
    std::vector<std::string> overrides;
    std::istringstream in(list);
    for (std::string l; std::getline(in, l);) overrides.push_back(l);
    simulation::scene_from_string(text, overrides, ".");
  });
  expect_both_outcomes(t, count);
}

TEST(FuzzReaders, LfdemConfigurations) {
  // The shared reference (N = 200) and a small file written by jamflow (17 digits, a shift).
  const std::vector<std::string> seeds = {
      read_text(kSource / "data" / "reference" / "D3N200VF0.45Bidi1.4_0.5Cubic_1.dat"),
      "# np1 np2 vf lx ly lz vf1 vf2 disp\n"
      "# 3 1 0.061261056745000965 10 10 10 0.041887902047863905 0.019373154697137064 2.5\n"
      "1.0000000000000000 2.0000000000000000 3.0000000000000000 1\n"
      "5.5 4.25 7.75 1\n"
      "8.125 8.5 1.5 1\n"
      "3.0 7.0 6.5 1.3999999999999999\n"};
  const int count = scaled(3000);
  const Tally t = fuzz("lfdem", seeds, count, 19, [](const std::string& text) {
    std::istringstream in(text);
    read_lfdem_configuration(in, "fuzz.dat");
  });
  expect_both_outcomes(t, count);
}

TEST(FuzzReaders, CampaignFiles) {
  // Named as if in campaigns/, so that their relative base scenes resolve. Small campaigns
  // are also expanded and every point validated, as `jamflow campaign` does first.
  const fs::path dir = kSource / "campaigns";
  const std::vector<std::string> seeds = {read_text(dir / "quick.toml"), read_text(dir / "flowcurve_phi056_FA0.3.toml"),
                                          read_text(dir / "finite_size_phi056.toml"),
                                          read_text(dir / "states_phi060_FA0.91.toml")};
  const int count = scaled(1500);
  const Tally t = fuzz("campaign", seeds, count, 20, [&](const std::string& text) {
    const campaign::CampaignSpec spec = campaign::campaign_from_string(text, (dir / "fuzz.toml").string());
    std::size_t points = 1;
    for (const auto& a : spec.axes) points *= a.values.size();
    if (points > 50) return;
    const auto expanded = campaign::expand_points(spec);
    campaign::validate_points(spec, expanded);
  });
  expect_both_outcomes(t, count);
}

TEST(FuzzReaders, FlowTables) {
  const std::vector<std::string> seeds = {read_text(kSource / "bench" / "results" / "fit_FA0" / "table.csv"),
                                          read_text(kSource / "bench" / "results" / "flow_curves_phi056" /
                                                    "flow_curves_phi056.csv")};
  const int count = scaled(3000);
  const Tally t = fuzz("table", seeds, count, 21, [](const std::string& text) {
    std::istringstream in(text);
    model::read_flow_table(in, "fuzz.csv");
  });
  expect_both_outcomes(t, count);
}

TEST(FuzzReaders, FitJson) {
  // fit.json as `jamflow diagram` reads it, and the model it builds from each F_A.
  const fs::path fits = kSource / "bench" / "results" / "fit_FA0";
  const std::vector<std::string> seeds = {read_text(fits / "fit.json"), read_text(fits / "FA0.3_four_phi" / "fit.json"),
                                          read_text(fits / "FA0.3_three_phi" / "fit.json")};
  const int count = scaled(3000);
  const Tally t = fuzz("fit_json", seeds, count, 22, [](const std::string& text) {
    std::istringstream in(text);
    model::read_fit_json(in, "fuzz.json");
  });
  expect_both_outcomes(t, count);
}

TEST(FuzzReaders, RunSummaries) {
  const fs::path runs = kSource / "tests" / "fixtures" / "model" / "runs";
  const std::vector<std::string> seeds = {read_text(runs / "phi056_FA03_s1" / "summary.json"),
                                          read_text(runs / "phi058_FA0_s50" / "summary.json"),
                                          read_text(runs / "phi056_FA03_s0.01" / "summary.json")};
  const int count = scaled(2000);
  const Tally t = fuzz("summary", seeds, count, 23, [](const std::string& text) {
    std::istringstream in(text);
    model::read_run_summary(in, "fuzz/summary.json", "fuzz");
  });
  expect_both_outcomes(t, count);
}

TEST(FuzzReaders, RheologyTablesOfARestart) {
  // rheology.csv as `jamflow run --restart` continues it (AtomicCsvTable::resume, then the
  // rows as numbers). The reader takes a path: each input goes through one temporary file.
  const auto header = simulation::rheology_header({"hydrodynamic", "contact", "repulsion", "attraction"});
  std::string seed = header[0];
  for (std::size_t k = 1; k < header.size(); ++k) seed += "," + header[k];
  seed += "\n";
  for (int row = 0; row < 4; ++row) {
    std::vector<double> v(header.size(), 0.0);
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = 0.005 * row + 0.37 * static_cast<double>(k) + 1e-3;
    std::string line;
    for (double x : v) line += (line.empty() ? "" : ",") + io::format_double_exact(x);
    seed += line + "\n";
  }
  const std::string path = ::testing::TempDir() + "jamflow_fuzz_rheology.csv";
  const int count = scaled(2000);
  const Tally t = fuzz("rheology", {seed}, count, 24, [&](const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
    const auto table = io::AtomicCsvTable::resume(path, header, 0.01 + 1e-12);
    simulation::rheology_rows(table);
  });
  std::remove(path.c_str());
  expect_both_outcomes(t, count);
}

}  // namespace
}  // namespace jamflow
