// Campaign files: axes, ranges, fixed overrides, errors, folder names, point validation.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "campaign/campaign_test_support.hpp"
#include "jamflow/campaign/spec.hpp"

using namespace jamflow::campaign;
using namespace jamflow::campaign::testing;

namespace {

CampaignSpec spec_with(const std::string& name, const std::string& body) {
  const auto dir = scratch_dir(name);
  return load_campaign(write_campaign(dir, name, body).string());
}

std::string error_of(const std::string& name, const std::string& body) {
  try {
    const auto spec = spec_with(name, body);
    validate_points(spec, expand_points(spec));
  } catch (const CampaignError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CampaignSpec, AxesInCanonicalOrderAndCartesianProduct) {
  const auto spec = spec_with("grid", R"(
[sweep]
"shear.stress" = [0.1, 1, 10]
"particles.count" = [500, 2000]
"attraction.contact_force" = [0, 0.3]
"particles.volume_fraction" = [0.56, 0.60]
"particles.seed" = [1, 2]
)");
  ASSERT_EQ(spec.axes.size(), 5u);
  EXPECT_EQ(spec.axes[0].key, "particles.volume_fraction");
  EXPECT_EQ(spec.axes[1].key, "attraction.contact_force");
  EXPECT_EQ(spec.axes[2].key, "particles.count");
  EXPECT_EQ(spec.axes[3].key, "particles.seed");
  EXPECT_EQ(spec.axes[4].key, "shear.stress");
  const auto points = expand_points(spec);
  EXPECT_EQ(points.size(), 2u * 2 * 2 * 2 * 3);
  EXPECT_EQ(points[0].folder, "phi0.56_FA0_N500_seed1_stress0.1");
  EXPECT_EQ(points.back().folder, "phi0.6_FA0.3_N2000_seed2_stress10");
  // Every combination of value indices exactly once.
  std::set<std::vector<std::size_t>> combos;
  for (const auto& p : points) combos.insert(p.value_index);
  EXPECT_EQ(combos.size(), points.size());
  // Integers stay TOML integers, floats stay floats (the scene's types).
  EXPECT_EQ(points[0].sets[2], "particles.count=500");
  EXPECT_EQ(points[0].sets[0], "particles.volume_fraction=0.56");
  EXPECT_EQ(points[0].sets[4], "shear.stress=0.1");
  EXPECT_EQ(spec.out_dir, (std::filesystem::path(spec.campaign_file).parent_path() / "runs").string());
}

TEST(CampaignSpec, LogRangeIsGeometricWithExactEnds) {
  const auto spec = spec_with("logrange", R"(
[sweep]
"shear.stress" = { log_from = 0.1, log_to = 100, points = 7 }
)");
  ASSERT_EQ(spec.axes.size(), 1u);
  const auto& v = spec.axes[0].values;
  ASSERT_EQ(v.size(), 7u);
  // 7 points over three decades: ratio 10^(1/2) between neighbours.
  for (std::size_t i = 0; i < v.size(); ++i)
    EXPECT_NEAR(*v[i].number, 0.1 * std::pow(10.0, 0.5 * static_cast<double>(i)), 1e-12 * *v[i].number);
  EXPECT_EQ(*v.front().number, 0.1);
  EXPECT_EQ(*v.back().number, 100.0);
  EXPECT_EQ(v[1].label, "0.316228");
  EXPECT_EQ(v[6].label, "100");
  EXPECT_EQ(v[6].toml, "100.0");  // a float, so the scene sees a float
  // The TOML text reads back as exactly the computed value.
  for (const auto& x : v) EXPECT_EQ(std::strtod(x.toml.c_str(), nullptr), *x.number);
}

TEST(CampaignSpec, LinearRangeAndSubTableKeys) {
  const auto spec = spec_with("linrange", R"(
[sweep.particles]
volume_fraction = { from = 0.50, to = 0.60, points = 3 }
[fixed]
"shear.strain" = 2.0
[fixed.contact]
friction = 0.5
)");
  ASSERT_EQ(spec.axes.size(), 1u);
  EXPECT_EQ(spec.axes[0].key, "particles.volume_fraction");
  EXPECT_NEAR(*spec.axes[0].values[1].number, 0.55, 1e-15);
  ASSERT_EQ(spec.fixed.size(), 2u);
  const auto points = expand_points(spec);
  const auto scenes = validate_points(spec, points);
  ASSERT_EQ(scenes.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(scenes[i].shear.strain, 2.0);                     // fixed
    EXPECT_EQ(scenes[i].declared.at("contact.friction"), 0.5);  // fixed, sub-table form
    EXPECT_EQ(scenes[i].particles.count, 100);                  // base scene
    EXPECT_EQ(scenes[i].particles.volume_fraction, *spec.axes[0].values[i].number);
  }
}

TEST(CampaignSpec, InvalidAxisKeyIsOneLineNamingTheKey) {
  const std::string e = error_of("badkey", "[sweep]\n\"particles.volum_fraction\" = [0.5]\n");
  EXPECT_NE(e.find("particles.volum_fraction"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(e.find("allowed"), std::string::npos) << e;
}

TEST(CampaignSpec, AKeyWithControlCharactersIsStillOneLine) {
  // Found by the fuzz pass at 10x its CI count under ASan (bench/results/sanitizer_fast_suite/):
  // a quoted key holding a newline was echoed verbatim, making a two-line message.
  const std::string e = error_of("newlinekey", "[sweep]\n\"particles.volume_fracti\\n\\r\\u0001\" = [0.5]\n");
  EXPECT_EQ(e.find_first_of("\n\r\x01"), std::string::npos) << e;
  EXPECT_NE(e.find("'particles.volume_fracti\\n\\r\\x01'"), std::string::npos) << e;
  EXPECT_NE(e.find("not a scene key"), std::string::npos) << e;
}

TEST(CampaignSpec, InvalidValuesAreCaughtByValidatingEveryPoint) {
  const std::string e = error_of("badvalue", "[sweep]\n\"particles.volume_fraction\" = [0.56, 0.70]\n");
  EXPECT_NE(e.find("phi0.7"), std::string::npos) << e;                     // the point
  EXPECT_NE(e.find("particles.volume_fraction"), std::string::npos) << e;  // the key
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  const std::string t = error_of("badtype", "[sweep]\n\"particles.count\" = [500.5]\n");
  EXPECT_NE(t.find("particles.count"), std::string::npos) << t;
}

TEST(CampaignSpec, OtherErrors) {
  EXPECT_NE(error_of("dup", "[sweep]\n\"shear.stress\" = [1, 1]\n").find("duplicate"), std::string::npos);
  EXPECT_NE(
      error_of("both", "[sweep]\n\"shear.stress\" = [1]\n[fixed]\n\"shear.stress\" = 2\n").find("fixed.shear.stress"),
      std::string::npos);
  EXPECT_NE(
      error_of("logneg", "[sweep]\n\"shear.stress\" = { log_from = -1, log_to = 1, points = 3 }\n").find("positive"),
      std::string::npos);
  EXPECT_NE(error_of("cont", "[sweep]\n\"particles.seed\" = [1, 2]\n[options]\ncontinuation = true\n")
                .find("options.continuation"),
            std::string::npos);
  EXPECT_NE(error_of("unknown", "[options]\nfoo = 1\n").find("options.foo"), std::string::npos);
  const std::string stress_sweep = "[sweep]\n\"shear.stress\" = [1, 2]\n[options]\n";
  EXPECT_NE(error_of("from_value", stress_sweep + "continuation = true\ncontinue_from = \"lowest\"\n")
                .find("options.continue_from: unknown value \"lowest\"; allowed: \"previous\", \"last_flowing\""),
            std::string::npos);
  EXPECT_NE(
      error_of("from_alone", stress_sweep + "continue_from = \"last_flowing\"\n").find("needs continuation = true"),
      std::string::npos);
  EXPECT_NE(error_of("empty", "[sweep]\n\"shear.stress\" = []\n").find("sweep.shear.stress"), std::string::npos);
  // Three 10000-point ranges are 1e12 points: refused before any is expanded or validated.
  const std::string range = " = { from = 1, to = 2, points = 10000 }\n";
  EXPECT_EQ(error_of("huge",
                     "[sweep]\n\"shear.stress\"" + range + "\"contact.kn\"" + range + "\"particles.seed\"" + range),
            "campaign: sweep: 1e+12 points; allowed: at most 100000 points in all");
  try {
    campaign_from_string("[campaign]\nname = \"x\"\nbase = \"missing.toml\"\n", "/tmp/none/c.toml");
    FAIL() << "missing base accepted";
  } catch (const CampaignError& e) {
    EXPECT_NE(std::string(e.what()).find("campaign.base"), std::string::npos);
  }
}

TEST(CampaignSpec, FolderNamesAreStableAndUnique) {
  const std::string body = R"(
[sweep]
"particles.volume_fraction" = [0.56, 0.58]
"attraction.contact_force" = [0, 0.1, 0.3, 1, 3]
"shear.stress" = { log_from = 0.01, log_to = 100, points = 12 }
"particles.count" = [500, 2000]
"contact.friction" = [1]
)";
  const auto a = expand_points(spec_with("stable_a", body));
  const auto b = expand_points(spec_with("stable_b", body));
  ASSERT_EQ(a.size(), 240u);
  std::set<std::string> names;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].folder, b[i].folder);
    names.insert(a[i].folder);
    for (char c : a[i].folder)
      EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || std::string("._+-").find(c) != std::string::npos);
  }
  EXPECT_EQ(names.size(), a.size());
  EXPECT_EQ(a[0].folder, "phi0.56_FA0_N500_mu1_stress0.01");
  // Values closer than %g resolves get more digits instead of colliding.
  const auto close = expand_points(spec_with("close", "[sweep]\n\"shear.stress\" = [1.0000001, 1.0000002]\n"));
  EXPECT_EQ(close[0].folder, "stress1.0000001");
  EXPECT_EQ(close[1].folder, "stress1.0000002");
}

TEST(CampaignSpec, AliasTable) {
  EXPECT_EQ(alias_for_key("particles.volume_fraction"), "phi");
  EXPECT_EQ(alias_for_key("attraction.contact_force"), "FA");
  EXPECT_EQ(alias_for_key("particles.count"), "N");
  EXPECT_EQ(alias_for_key("shear.stress"), "stress");
  EXPECT_EQ(alias_for_key("integrator.disp_max"), "disp_max");
}

TEST(CampaignSpec, ContinuationChainsRunUpInStress) {
  const auto spec = spec_with("chains", R"(
[sweep]
"particles.volume_fraction" = [0.56, 0.58]
"shear.stress" = [10, 0.1, 1]
[options]
continuation = true
)");
  const auto points = expand_points(spec);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0].folder, "phi0.56_stress0.1");
  EXPECT_FALSE(points[0].previous.has_value());
  EXPECT_EQ(points[1].folder, "phi0.56_stress1");
  EXPECT_EQ(points[1].previous.value(), 0u);
  EXPECT_EQ(points[2].previous.value(), 1u);
  EXPECT_FALSE(points[3].previous.has_value());
  EXPECT_EQ(points[3].chain, 1u);
  EXPECT_EQ(points[5].chain, 1u);
  EXPECT_EQ(final_configuration_path("/r/x"), "/r/x/final_configuration.dat");
}

TEST(CampaignSpec, ContinuationSourceSkipsArrestedPointsOnlyWithLastFlowing) {
  const std::string text = R"(
[sweep]
"particles.volume_fraction" = [0.56, 0.58]
"shear.stress" = [0.1, 1, 2, 5]
[options]
continuation = true
)";
  auto spec = spec_with("source", text);
  const auto points = expand_points(spec);
  // Chain 0: 0.1 flowed, 1 jammed, 2 flowed. Chain 1: 0.1 unyielded, 1 jammed.
  const std::vector<std::string> states = {"flowing",   "shear_jammed", "flowing", "",
                                           "unyielded", "shear_jammed", "",        ""};
  EXPECT_EQ(continuation_source(spec, points, 2, states), std::optional<std::size_t>(1));  // previous: the jammed one
  spec.continue_from = ContinueFrom::last_flowing;
  EXPECT_EQ(continuation_source(spec, points, 0, states), std::nullopt);  // chain start
  EXPECT_EQ(continuation_source(spec, points, 1, states), std::optional<std::size_t>(0));
  EXPECT_EQ(continuation_source(spec, points, 2, states), std::optional<std::size_t>(0));  // over the jammed 1
  EXPECT_EQ(continuation_source(spec, points, 3, states), std::optional<std::size_t>(2));
  EXPECT_EQ(continuation_source(spec, points, 6, states), std::nullopt);  // nothing below flowed: own scene
  EXPECT_EQ(continuation_source(spec, points, 5, states), std::nullopt);  // never into the other chain
  EXPECT_EQ(spec_with("source2", text + "continue_from = \"last_flowing\"\n").continue_from,
            ContinueFrom::last_flowing);
}

TEST(CampaignSpec, ShellQuote) {
  EXPECT_EQ(shell_quote("shear.stress=0.1"), "shear.stress=0.1");
  EXPECT_EQ(shell_quote("solver.petsc_options=\"-pc_type gamg\""), "'solver.petsc_options=\"-pc_type gamg\"'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

TEST(CampaignSpec, ExampleCampaignsValidate) {
  for (const char* name : {"quick.toml", "prl_flow_curves.toml"}) {
    const auto spec = load_campaign(std::string(JAMFLOW_SOURCE_DIR) + "/campaigns/" + name);
    const auto points = expand_points(spec);
    EXPECT_EQ(validate_points(spec, points).size(), points.size()) << name;
  }
  EXPECT_EQ(expand_points(load_campaign(std::string(JAMFLOW_SOURCE_DIR) + "/campaigns/prl_flow_curves.toml")).size(),
            240u);
}
