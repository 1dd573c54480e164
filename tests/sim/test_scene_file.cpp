// Scene files: defaults, the data-samples scenes, and every way a scene can be wrong.
#include <catch2/catch.hpp>

#include "fragkit/error.hpp"
#include "fragkit/sim/scene_file.hpp"

using namespace fragkit::sim;
using Catch::Contains;

namespace {
std::string scene_path(const std::string& name) {
  return std::string(FRAGKIT_DATA_DIR) + "/scenes/" + name;
}
}  // namespace

TEST_CASE("Scene: the embedded default is the 4 mm PP sphere of the letter and validates",
          "[sim][scene]") {
  const Scene s = default_scene();
  CHECK_NOTHROW(s.validate());
  CHECK(s.sample.sphere_diameter == 4e-3);
  // calibrated to polypropylene (E = 1.3 GPa, nu = 0.21, bulk density 900 kg/m^3)
  CHECK(s.sample.density == 900.0);
  CHECK(s.sample.density_kind == DensityKind::bulk);
  CHECK(s.sample.bonding == BondingRule::touching);
  CHECK(s.sample.touching_gap == 0.005);
  CHECK(s.beam.law == "timoshenko");
  CHECK(s.beam.youngs_modulus == 2.80903e9);
  CHECK(s.beam.shear_coefficient == 0.981734);
  CHECK(s.impact.velocity == 75.0);
  CHECK(s.breaking.threshold_strain == 0.02);
  CHECK(s.breaking.threshold_bending_deg == 1.0);
  REQUIRE(s.healing.healing_time.has_value());
  CHECK(*s.healing.healing_time == 0.0);
  CHECK(s.sample.target_particles == 2000);
  // the stop rule: 1000 steps and at least 10 us, restarted by openings
  CHECK(s.integration.quiet_steps == 1000);
  CHECK(s.integration.quiet_time == 10e-6);
  CHECK(s.integration.quiet_counts == QuietCounts::fragments);
  CHECK(s.integration.split_time == 1e-6);
}

TEST_CASE("Scene: the data-samples scenes parse to the letter's limiting cases", "[sim][scene]") {
  const Scene t = read_scene_file(scene_path("tension.toml"));
  CHECK(t.name == "tension");
  CHECK(t.breaking.threshold_bending_deg == 200.0);
  CHECK_FALSE(t.healing.healing_time.has_value());
  const Scene b = read_scene_file(scene_path("bending.toml"));
  CHECK(b.breaking.threshold_bending_deg == 1.0);
  CHECK_FALSE(b.healing.healing_time.has_value());
  const Scene h = read_scene_file(scene_path("bending_healing.toml"));
  CHECK(h.breaking.threshold_bending_deg == 1.0);
  REQUIRE(h.healing.healing_time.has_value());
  CHECK(*h.healing.healing_time == 0.0);
  const Scene s = read_scene_file(scene_path("smoke.toml"));
  CHECK(s.sample.target_particles == 300);
  CHECK(s.integration.max_time == 3e-5);
  CHECK_FALSE(s.output.progress);
  for (const Scene* x : {&t, &b, &h}) CHECK(x->impact.velocity == 75.0);
}

TEST_CASE("Scene: scene_to_toml reads back to the same scene, key by key", "[sim][scene]") {
  Scene s = default_scene();
  s.name = "round \"trip\" \\ test";
  s.sample.packing_file = "C:\\dir\\pack.xyzr";
  s.integration.integrator = Integrator::gear5;
  s.integration.time_step = 1.25e-9;
  s.sample.seed = 123456789012345ull;
  s.output.snapshots = true;
  s.breaking.weibull_shape = 3;
  s.integration.quiet_time = 2.5e-6;
  s.integration.quiet_counts = QuietCounts::breaks_and_heals;
  const Scene r = parse_scene(scene_to_toml(s), "roundtrip");
  for (const SceneKey& k : scene_keys()) {
    INFO(k.full_name());
    CHECK(to_text(k.get(r)) == to_text(k.get(s)));
  }
  // the absent optional stays absent
  Scene brittle = r;
  brittle.healing.healing_time.reset();
  CHECK_FALSE(parse_scene(scene_to_toml(brittle, false)).healing.healing_time.has_value());
}

TEST_CASE("Scene: every key of the Scene struct is in the registry once", "[sim][scene]") {
  std::size_t n = 0;
  for (const SceneKey& k : scene_keys()) {
    CHECK(find_scene_key(k.full_name()) == &k);
    CHECK_FALSE(k.doc.empty());
    ++n;
  }
  CHECK(n >= 38);
  CHECK(to_text(KeyValue(1.3e9)) == "1.3e9");
  CHECK(to_text(KeyValue(1.25e-9)) == "1.25e-9");
  CHECK(to_text(KeyValue(0.004)) == "0.004");
  const std::string doc = scene_documentation();
  CHECK(doc.find("breaking.threshold_bending_deg") != std::string::npos);
  CHECK(doc.find("0 < sphere_diameter [m], finite") != std::string::npos);
}

TEST_CASE("Scene: an unknown key or section is refused, naming it and listing the allowed ones",
          "[sim][scene]") {
  CHECK_THROWS_WITH(parse_scene("[sample]\nsphere_diametre = 4e-3\n", "typo.toml"),
                    Contains("scene 'typo.toml', line 2") &&
                        Contains("unknown key sample.sphere_diametre") &&
                        Contains("allowed keys in [sample]: sphere_diameter, target_particles"));
  CHECK_THROWS_WITH(
      parse_scene("[samples]\nseed = 1\n", "sec.toml"),
      Contains("unknown section [samples]; allowed sections: sample, beam, breaking"));
  CHECK_THROWS_WITH(parse_scene("velocity = 3\n", "top.toml"),
                    Contains("unknown top-level key 'velocity'"));
}

TEST_CASE("Scene: a value of the wrong type is refused, naming expected and found",
          "[sim][scene]") {
  CHECK_THROWS_WITH(
      parse_scene("[sample]\ntarget_particles = 2.5\n", "t.toml"),
      Contains("sample.target_particles must be an integer, found a floating-point number"));
  CHECK_THROWS_WITH(parse_scene("[impact]\nvelocity = \"fast\"\n", "t.toml"),
                    Contains("impact.velocity must be a number, found a string"));
  CHECK_THROWS_WITH(parse_scene("[output]\nsnapshots = 1\n", "t.toml"),
                    Contains("output.snapshots must be true or false, found an integer"));
  CHECK_THROWS_WITH(parse_scene("[integration]\nintegrator = \"euler\"\n", "t.toml"),
                    Contains("Scene::integration.integrator = \"euler\". Violated constraint: "
                             "integrator is one of velocity_verlet, gear5"));
  // an integer is a fine real
  CHECK(parse_scene("[impact]\nvelocity = 100\n").impact.velocity == 100.0);
}

TEST_CASE("Scene: an out-of-range value is refused with key, value, rule and line",
          "[sim][scene]") {
  CHECK_THROWS_WITH(parse_scene("\n[sample]\nsphere_diameter = -1.0\n", "r.toml"),
                    Contains("scene 'r.toml', line 3: Scene::sample.sphere_diameter = -1. Violated "
                             "constraint: 0 < sphere_diameter [m], finite"));
  CHECK_THROWS_WITH(parse_scene("[breaking]\nthreshold_bending_deg = 0\n", "r.toml"),
                    Contains("Scene::breaking.threshold_bending_deg = 0. Violated constraint: 0 < "
                             "threshold_bending_deg <= 360 [deg]"));
  CHECK_THROWS_WITH(parse_scene("[healing]\nhealing_time = -1e-6\n", "r.toml"),
                    Contains("healing.healing_time = -1e-6") &&
                        Contains("0 <= healing_time [s], finite (or absent)"));
  CHECK_THROWS_WITH(parse_scene("[contact]\npoisson_ratio = 0.5\n", "r.toml"),
                    Contains("-1 < poisson_ratio < 0.5"));
  CHECK_THROWS_WITH(parse_scene("[impact]\nvelocity = inf\n", "r.toml"),
                    Contains("impact.velocity = inf"));
  CHECK_THROWS_WITH(parse_scene("[integration]\nquiet_steps = 0\n", "r.toml"),
                    Contains("1 <= quiet_steps"));
  CHECK_THROWS_WITH(parse_scene("[integration]\nquiet_time = 0.0\n", "r.toml"),
                    Contains("scene 'r.toml', line 2: Scene::integration.quiet_time = 0. Violated "
                             "constraint: 0 < quiet_time [s], finite"));
  CHECK_THROWS_WITH(parse_scene("[integration]\nquiet_time = inf\n", "r.toml"),
                    Contains("Scene::integration.quiet_time = inf"));
  CHECK_THROWS_WITH(parse_scene("[integration]\nquiet_counts = \"heals\"\n", "r.toml"),
                    Contains("Scene::integration.quiet_counts = \"heals\". Violated constraint: "
                             "quiet_counts is one of openings, breaks, breaks_and_heals"));
  CHECK_THROWS_WITH(parse_scene("[sample]\nseed = -3\n", "r.toml"), Contains("sample.seed = -3"));
  CHECK_THROWS_WITH(
      parse_scene("[sample]\ntouching_gap = 0.0\n", "r.toml"),
      Contains("Scene::sample.touching_gap = 0. Violated constraint: 0 < touching_gap "
               "<= 1, finite"));
  CHECK_THROWS_WITH(parse_scene("[sample]\npacker_start_fraction = 0.7\n", "r.toml"),
                    Contains("Scene::sample.packer_start_fraction = 0.7. Violated constraint: 0.3 "
                             "<= packer_start_fraction <= 0.645"));
  CHECK_THROWS_WITH(parse_scene("[sample]\nbonding = \"contact\"\n", "r.toml"),
                    Contains("sample.bonding") && Contains("delaunay") && Contains("touching"));
  const Scene t = parse_scene("[sample]\nbonding = \"touching\"\ntouching_gap = 0.01\n", "t.toml");
  CHECK(t.sample.bonding == BondingRule::touching);
  CHECK(t.sample.touching_gap == 0.01);
  CHECK(SampleParams{}.bonding ==
        BondingRule::delaunay);  // the key's default (the scene sets touching)
}

TEST_CASE("Scene: cross-key rules and direct validation name the key", "[sim][scene]") {
  Scene s = default_scene();
  s.integration.time_step = 1.0;
  CHECK_THROWS_WITH(s.validate(), Contains("Scene::integration.time_step = 1. Violated constraint: "
                                           "time_step <= integration.max_time"));
  s = default_scene();
  s.beam.shear_modulus = 0;
  CHECK_THROWS_WITH(
      s.validate(),
      Contains("Scene::beam.shear_modulus = 0. Violated constraint: 0 < shear_modulus [Pa]"));
  s = default_scene();
  s.integration.quiet_time = std::nan("");
  CHECK_THROWS_WITH(s.validate(), Contains("Scene::integration.quiet_time = nan. Violated "
                                           "constraint: 0 < quiet_time [s], finite"));
  s = default_scene();
  s.output.time_series_interval = std::nan("");
  CHECK_THROWS_WITH(s.validate(), Contains("output.time_series_interval = nan"));
}

TEST_CASE("Scene: a TOML syntax error names the file, line and column", "[sim][scene]") {
  CHECK_THROWS_WITH(parse_scene("[sample]\nseed = = 3\n", "syntax.toml"),
                    Contains("'syntax.toml': line 2, column"));
  CHECK_THROWS_WITH(read_scene_file(std::string(FRAGKIT_DATA_DIR) + "/scenes/none.toml"),
                    Contains("none.toml") && Contains("file does not exist"));
}

TEST_CASE("Scene: --set overrides apply, and bad ones are refused with the assignment",
          "[sim][scene]") {
  Scene s = default_scene();
  apply_override(s, "impact.velocity=120");
  CHECK(s.impact.velocity == 120.0);
  apply_override(s, " sample.target_particles = 500 ");
  CHECK(s.sample.target_particles == 500);
  apply_override(s, "healing.healing_time=none");
  CHECK_FALSE(s.healing.healing_time.has_value());
  apply_override(s, "healing.healing_time=1e-6");
  CHECK(*s.healing.healing_time == 1e-6);
  apply_override(s, "integration.integrator=gear5");
  CHECK(s.integration.integrator == Integrator::gear5);
  apply_override(s, "output.snapshots=true");
  CHECK(s.output.snapshots);
  apply_override(s, "sample.cache_dir='/tmp/my cache'");
  CHECK(s.sample.cache_dir == "/tmp/my cache");
  apply_override(s, "name=sweep-1");
  CHECK(s.name == "sweep-1");

  CHECK_THROWS_WITH(apply_override(s, "impact.velocity"),
                    Contains("--set 'impact.velocity': expected section.key=value"));
  CHECK_THROWS_WITH(apply_override(s, "impact.speed=3"),
                    Contains("unknown key impact.speed; allowed keys in [impact]: velocity"));
  CHECK_THROWS_WITH(apply_override(s, "foo.bar=3"),
                    Contains("unknown key foo.bar; keys are section.key with sections sample"));
  CHECK_THROWS_WITH(apply_override(s, "impact.velocity=fast"),
                    Contains("impact.velocity must be a number, found 'fast'"));
  CHECK_THROWS_WITH(apply_override(s, "sample.target_particles=1e3"),
                    Contains("must be an integer, found '1e3'"));
  CHECK_THROWS_WITH(apply_override(s, "output.snapshots=yes"), Contains("must be true or false"));
  CHECK_THROWS_WITH(apply_override(s, "impact.velocity=-5"),
                    Contains("--set 'impact.velocity=-5': Scene::impact.velocity = -5. Violated "
                             "constraint: 0 < velocity <= 10000 [m/s]"));
  CHECK_THROWS_WITH(apply_override(s, "impact.velocity=none"),
                    Contains("must be a number, found 'none'"));
  CHECK(s.impact.velocity == 120.0);  // refused overrides change nothing
}

#include <fstream>
#include <map>
#include <regex>

TEST_CASE("Scene: every field declared in scene.hpp has a registry key (and no key is stale)",
          "[sim][scene]") {
  // Reads the header the library was built from: a field added to a *Params struct without
  // a scene_keys() entry fails here, naming it.
  std::ifstream in(std::string(FRAGKIT_DATA_DIR) + "/../sim/include/fragkit/sim/scene.hpp");
  REQUIRE(in);
  const std::map<std::string, std::string> section = {
      {"SampleParams", "sample"},     {"BeamParams", "beam"},
      {"BreakingParams", "breaking"}, {"HealingParams", "healing"},
      {"ContactParams", "contact"},   {"WallParams", "wall"},
      {"ImpactParams", "impact"},     {"IntegrationParams", "integration"},
      {"OutputParams", "output"}};
  const std::regex open_struct(R"(^struct (\w+) \{)"),
      field(R"(^\s+[\w:<>]+\s+(\w+)\s*(=[^;]*)?;)");
  std::string current;
  std::size_t fields = 0;
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find("//"));  // comments may hold anything
    std::smatch m;
    if (std::regex_search(line, m, open_struct)) {
      current = m[1];
      continue;
    }
    if (line.rfind("};", 0) == 0) current.clear();
    if (current.empty() || !std::regex_search(line, m, field) ||
        line.find('(') != std::string::npos)
      continue;
    std::string key;
    if (current == "Scene") {
      if (m[1] != "name") continue;  // the sub-struct members
      key = "name";
    } else {
      const auto s = section.find(current);
      if (s == section.end()) continue;
      key = s->second + "." + std::string(m[1]);
    }
    INFO(key);
    CHECK(find_scene_key(key) != nullptr);
    ++fields;
  }
  CHECK(fields == scene_keys().size());
}
