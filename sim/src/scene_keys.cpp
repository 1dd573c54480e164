// The scene key registry: one entry per key (name, type, range, unit, meaning, accessors).
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

#include "fragkit/sim/scene_file.hpp"

namespace fragkit::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxInt = 9.2e18;  // below 2^63: every int64 key's upper bound

struct Range {
  double lo, hi;
  bool lo_open, hi_open;
};
constexpr Range positive{0, kInf, true, true};       // 0 < v
constexpr Range non_negative{0, kInf, false, true};  // 0 <= v
constexpr Range any_bool{0, 0, false, false};

// The names of a choice key's values, in enum order.
template <class E>
std::vector<std::string> choice_names();
template <>
std::vector<std::string> choice_names<Integrator>() {
  return {"velocity_verlet", "gear5"};
}
template <>
std::vector<std::string> choice_names<DensityKind>() {
  return {"particle", "bulk"};
}

template <>
std::vector<std::string> choice_names<BondingRule>() {
  return {"delaunay", "touching"};
}
template <>
std::vector<std::string> choice_names<QuietCounts>() {
  return {"openings", "breaks", "breaks_and_heals", "fragments"};
}

template <class E>
constexpr bool is_choice = std::is_same_v<E, Integrator> || std::is_same_v<E, DensityKind> ||
                           std::is_same_v<E, BondingRule> || std::is_same_v<E, QuietCounts>;

// Builds a key for field `f` of sub-struct `s` of Scene. The field type decides the key
// type: double, optional<double>, integers, bool, std::string, Integrator.
template <class Sub, class Field>
SceneKey key(const char* section, const char* name, Sub Scene::*s, Field Sub::*f, Range r,
             const char* unit, const char* doc) {
  SceneKey k;
  // Move-assign: operator=(const char*) trips GCC 12's false -Wrestrict (PR 105329).
  k.section = std::string(section);
  k.name = std::string(name);
  k.lo = r.lo;
  k.hi = r.hi;
  k.lo_open = r.lo_open;
  k.hi_open = r.hi_open;
  k.unit = std::string(unit);
  k.doc = std::string(doc);
  if constexpr (std::is_same_v<Field, double>) {
    k.type = KeyType::real;
    k.get = [=](const Scene& sc) -> KeyValue { return sc.*s.*f; };
    k.set = [=](Scene& sc, const KeyValue& v) { sc.*s.*f = std::get<double>(v); };
  } else if constexpr (std::is_same_v<Field, std::optional<double>>) {
    k.type = KeyType::real;
    k.optional = true;
    k.get = [=](const Scene& sc) -> KeyValue {
      const auto& o = sc.*s.*f;
      return o ? KeyValue(*o) : KeyValue(std::monostate{});
    };
    k.set = [=](Scene& sc, const KeyValue& v) {
      if (std::holds_alternative<std::monostate>(v))
        (sc.*s.*f).reset();
      else
        sc.*s.*f = std::get<double>(v);
    };
  } else if constexpr (std::is_same_v<Field, bool>) {
    k.type = KeyType::boolean;
    k.get = [=](const Scene& sc) -> KeyValue { return sc.*s.*f; };
    k.set = [=](Scene& sc, const KeyValue& v) { sc.*s.*f = std::get<bool>(v); };
  } else if constexpr (std::is_integral_v<Field>) {
    k.type = KeyType::integer;
    k.get = [=](const Scene& sc) -> KeyValue { return static_cast<std::int64_t>(sc.*s.*f); };
    k.set = [=](Scene& sc, const KeyValue& v) {
      sc.*s.*f = static_cast<Field>(std::get<std::int64_t>(v));
    };
  } else if constexpr (std::is_same_v<Field, std::string>) {
    k.type = KeyType::text;
    k.get = [=](const Scene& sc) -> KeyValue { return sc.*s.*f; };
    k.set = [=](Scene& sc, const KeyValue& v) { sc.*s.*f = std::get<std::string>(v); };
  } else if constexpr (is_choice<Field>) {
    k.type = KeyType::choice;
    k.choices = choice_names<Field>();
    k.get = [=](const Scene& sc) -> KeyValue {
      return choice_names<Field>().at(static_cast<std::size_t>(sc.*s.*f));
    };
    k.set = [=](Scene& sc, const KeyValue& v) {
      const auto names = choice_names<Field>();
      const auto it = std::find(names.begin(), names.end(), std::get<std::string>(v));
      // check() has refused unknown names before set is called
      sc.*s.*f = static_cast<Field>(it == names.end() ? 0 : it - names.begin());
    };
  } else {
    static_assert(std::is_same_v<Field, void>, "scene key of unsupported type");
  }
  return k;
}

// [sample]: the sphere, its packing and bonding rule.
void add_sample_keys(std::vector<SceneKey>& k) {
  using S = Scene;
  // [sample]
  k.push_back(key("sample", "sphere_diameter", &S::sample, &SampleParams::sphere_diameter, positive,
                  "m", "diameter D of the sphere"));
  k.push_back(key("sample", "target_particles", &S::sample, &SampleParams::target_particles,
                  Range{2, 1e8, false, false}, "", "particle count N carved into the sphere"));
  k.push_back(key("sample", "size_spread", &S::sample, &SampleParams::size_spread,
                  Range{0, 0.5, false, true}, "1",
                  "particle diameters uniform in d_mean (1 +- size_spread)"));
  k.push_back(key("sample", "density", &S::sample, &SampleParams::density, positive, "kg/m^3",
                  "density: of the particles' material (density_kind = particle) or of the sphere "
                  "as a whole (bulk)"));
  k.push_back(
      key("sample", "density_kind", &S::sample, &SampleParams::density_kind, any_bool, "",
          "particle: density is the particles' material density; bulk: the sphere's bulk "
          "density, its mass density x pi D^3 / 6 (particles get density / solid fraction)"));
  k.push_back(key("sample", "seed", &S::sample, &SampleParams::seed,
                  Range{0, kMaxInt, false, false}, "", "seed of the packing (positions, radii)"));
  k.push_back(key("sample", "packing_file", &S::sample, &SampleParams::packing_file, any_bool, "",
                  "read positions/radii (+bonds) from this text or HDF5 file instead of packing"));
  k.push_back(key("sample", "packing_length_unit", &S::sample, &SampleParams::packing_length_unit,
                  positive, "m",
                  "metres per length unit of a text packing_file (1e-3 for millimetres)"));
  k.push_back(
      key("sample", "bond_file", &S::sample, &SampleParams::bond_file, any_bool, "",
          "bond list 'i j [tag]' for packing_file (ids as in that file); empty: Delaunay bonds"));
  k.push_back(key("sample", "cache_dir", &S::sample, &SampleParams::cache_dir, any_bool, "",
                  "cache packings in this folder, keyed by a hash of the sample parameters"));
  k.push_back(key("sample", "bonding", &S::sample, &SampleParams::bonding, any_bool, "",
                  "which Delaunay edges become beams: delaunay = those no longer than "
                  "bond_length_factor x (r_i + r_j); touching = those with gap l0 / (r_i + r_j) - "
                  "1 < touching_gap (each rule reads only its own key)"));
  k.push_back(key("sample", "bond_length_factor", &S::sample, &SampleParams::bond_length_factor,
                  Range{1, 5, false, false}, "1",
                  "keep Delaunay edges no longer than this x touching distance r_i + r_j (used by "
                  "bonding = delaunay only)"));
  k.push_back(key("sample", "touching_gap", &S::sample, &SampleParams::touching_gap,
                  Range{0, 1, true, false}, "1",
                  "bond a Delaunay edge when its gap l0 / (r_i + r_j) - 1 < touching_gap (used by "
                  "bonding = touching only)"));
  k.push_back(key("sample", "packer_start_fraction", &S::sample,
                  &SampleParams::packer_start_fraction, Range{0.3, 0.645, false, false}, "1",
                  "solid fraction of the random gas the packer quenches: 0.625 gives bulk 0.621, "
                  "0.635 (near jamming) 0.631 at ~8 x the time; a gas that does not relax is "
                  "retried 0.0025 lower"));
}

// [beam], [breaking], [healing]: the bonds and how they break and heal.
void add_material_keys(std::vector<SceneKey>& k) {
  using S = Scene;
  // [beam]
  k.push_back(key("beam", "youngs_modulus", &S::beam, &BeamParams::youngs_modulus, positive, "Pa",
                  "beam Young's modulus E_b"));
  k.push_back(key("beam", "shear_modulus", &S::beam, &BeamParams::shear_modulus, positive, "Pa",
                  "beam shear modulus G_b"));
  k.push_back(key("beam", "diameter_ratio", &S::beam, &BeamParams::diameter_ratio,
                  Range{0, 2, true, false}, "1",
                  "beam diameter / mean diameter of its two particles"));
  {
    SceneKey law = key("beam", "law", &S::beam, &BeamParams::law, any_bool, "",
                       "beam theory: euler_bernoulli (shear-rigid) or timoshenko (shear-flexible, "
                       "Phi = 12 EI/(kappa G_b A l0^2))");
    law.type = KeyType::choice;
    law.choices = {"euler_bernoulli", "timoshenko"};
    k.push_back(law);
  }
  k.push_back(key("beam", "shear_coefficient", &S::beam, &BeamParams::shear_coefficient,
                  Range{0, 1000, true, false}, "1",
                  "Timoshenko shear coefficient kappa (circular section about 0.9; used by law = "
                  "timoshenko only)"));
  // [breaking]
  k.push_back(key("breaking", "threshold_strain", &S::breaking, &BreakingParams::threshold_strain,
                  Range{0, 1, true, false}, "1",
                  "strain threshold eps_th of the breaking rule, paper Eq. (1)"));
  k.push_back(key("breaking", "threshold_bending_deg", &S::breaking,
                  &BreakingParams::threshold_bending_deg, Range{0, 360, true, false}, "deg",
                  "bending threshold Theta_th of the breaking rule, paper Eq. (1)"));
  k.push_back(key("breaking", "weibull_shape", &S::breaking, &BreakingParams::weibull_shape,
                  Range{0, 100, false, false}, "1",
                  "Weibull shape k of the per-beam thresholds; 0 = no disorder"));
  k.push_back(key("breaking", "disorder_seed", &S::breaking, &BreakingParams::disorder_seed,
                  Range{0, kMaxInt, false, false}, "", "seed of the threshold disorder"));
  // [healing]
  k.push_back(
      key("healing", "healing_time", &S::healing, &HealingParams::healing_time, non_negative, "s",
          "t_h: pressed pairs without a beam get a new one after this time; absent = brittle"));
  k.push_back(key("healing", "any_touching_pair", &S::healing, &HealingParams::any_touching_pair,
                  any_bool, "",
                  "true: any touching pair may heal; false: only pairs whose beam broke"));
  k.push_back(key("healing", "pressed_below_rest_length", &S::healing,
                  &HealingParams::pressed_below_rest_length, any_bool, "",
                  "pressed means: true = closer than the last beam's rest length l0 (never bonded: "
                  "r_i + r_j); false = overlapping"));
}

// [contact], [wall], [impact]: Hertz contacts, the wall and the impact.
void add_contact_keys(std::vector<SceneKey>& k) {
  using S = Scene;
  // [contact]
  k.push_back(key("contact", "youngs_modulus", &S::contact, &ContactParams::youngs_modulus,
                  positive, "Pa", "particle Young's modulus for Hertz contacts"));
  k.push_back(key("contact", "poisson_ratio", &S::contact, &ContactParams::poisson_ratio,
                  Range{-1, 0.5, true, true}, "1", "particle Poisson ratio"));
  k.push_back(key("contact", "normal_damping", &S::contact, &ContactParams::normal_damping,
                  non_negative, "1/s", "normal damping rate gamma_n (F = -gamma_n m_eff v_n)"));
  k.push_back(key("contact", "friction_coefficient", &S::contact,
                  &ContactParams::friction_coefficient, non_negative, "1",
                  "Coulomb friction mu; 0 = no friction, no tangential history"));
  k.push_back(key("contact", "tangential_damping", &S::contact, &ContactParams::tangential_damping,
                  non_negative, "1/s",
                  "gamma_t: F_t = -min(mu F_n, gamma_t m_eff |v_t|) v_t^ (only with friction)"));
  // [wall]
  k.push_back(key("wall", "youngs_modulus", &S::wall, &WallParams::youngs_modulus, positive, "Pa",
                  "wall Young's modulus"));
  k.push_back(key("wall", "poisson_ratio", &S::wall, &WallParams::poisson_ratio,
                  Range{-1, 0.5, true, true}, "1", "wall Poisson ratio"));
  // [impact]
  k.push_back(key("impact", "velocity", &S::impact, &ImpactParams::velocity,
                  Range{0, 1e4, true, false}, "m/s", "impact speed v0 towards the wall"));
}

// [integration], [output]: time stepping, the stop rule and what is written.
void add_run_keys(std::vector<SceneKey>& k) {
  using S = Scene;
  // [integration]
  k.push_back(key("integration", "integrator", &S::integration, &IntegrationParams::integrator,
                  any_bool, "", "time integrator"));
  k.push_back(key("integration", "time_step", &S::integration, &IntegrationParams::time_step,
                  positive, "s",
                  "time step dt; absent = automatic; above the stable bound = refused"));
  k.push_back(key("integration", "safety", &S::integration, &IntegrationParams::safety,
                  Range{0, 1, true, false}, "1", "automatic dt = safety x stable bound"));
  k.push_back(key("integration", "max_time", &S::integration, &IntegrationParams::max_time,
                  positive, "s", "stop at this simulated time"));
  k.push_back(key("integration", "quiet_steps", &S::integration, &IntegrationParams::quiet_steps,
                  Range{1, kMaxInt, false, false}, "",
                  "stop after this many counted steps without an event (quiet_counts), counted "
                  "after first contact while no particle of the largest fragment touches the "
                  "wall"));
  k.push_back(key("integration", "quiet_time", &S::integration, &IntegrationParams::quiet_time,
                  positive, "s",
                  "... and at least this much simulated time: the stop window is max(quiet_steps, "
                  "quiet_time / dt) steps"));
  k.push_back(key("integration", "quiet_counts", &S::integration, &IntegrationParams::quiet_counts,
                  any_bool, "",
                  "events that restart the stop window: openings (breaks not healed again within "
                  "t_h + 2 steps), breaks, breaks_and_heals, or fragments (changes of the "
                  "fragment partition: a split once it lasted split_time, a join at once)"));
  k.push_back(key("integration", "split_time", &S::integration, &IntegrationParams::split_time,
                  positive, "s",
                  "quiet_counts = fragments with healing: a split counts once the beams that held "
                  "the fragment stayed broken this long (and at least t_h + 2 steps)"));
  k.push_back(key("integration", "threads", &S::integration, &IntegrationParams::threads,
                  Range{0, 4096, false, false}, "", "OpenMP threads; 0 = all cores"));
  k.push_back(key("integration", "neighbour_skin", &S::integration,
                  &IntegrationParams::neighbour_skin, Range{0, 10, false, false}, "1",
                  "Verlet-list skin / mean particle radius: pairs closer than r_i + r_j + skin "
                  "are listed; rebuilt once a particle moved its margin (at least skin/2, up to "
                  "half the gap to its nearest unlisted particle; changes the cost, results by "
                  "round-off only)"));
  // [output]
  k.push_back(key("output", "time_series", &S::output, &OutputParams::time_series, any_bool, "",
                  "write energies, broken/healed counts and wall force versus time"));
  k.push_back(key("output", "time_series_interval", &S::output, &OutputParams::time_series_interval,
                  positive, "s", "sampling interval of the time series"));
  k.push_back(key("output", "bond_log", &S::output, &OutputParams::bond_log, any_bool, "",
                  "write every break and heal (time, position, mode)"));
  k.push_back(key("output", "final_state", &S::output, &OutputParams::final_state, any_bool, "",
                  "write final particle and beam states"));
  k.push_back(key("output", "snapshots", &S::output, &OutputParams::snapshots, any_bool, "",
                  "write snapshots + XDMF for ParaView"));
  k.push_back(key("output", "snapshot_interval", &S::output, &OutputParams::snapshot_interval,
                  positive, "s", "interval between snapshots"));
  k.push_back(key("output", "progress", &S::output, &OutputParams::progress, any_bool, "",
                  "status line on stderr"));
}

std::vector<SceneKey> make_keys() {
  std::vector<SceneKey> k;
  {
    SceneKey n;
    n.name = std::string("name");
    n.type = KeyType::text;
    n.doc = std::string("name of the scene (stored in run files and fragment tables)");
    n.get = [](const Scene& sc) -> KeyValue { return sc.name; };
    n.set = [](Scene& sc, const KeyValue& v) { sc.name = std::get<std::string>(v); };
    k.push_back(n);
  }
  add_sample_keys(k);
  add_material_keys(k);
  add_contact_keys(k);
  add_run_keys(k);
  return k;
}

}  // namespace

const std::vector<SceneKey>& scene_keys() {
  static const std::vector<SceneKey> keys = make_keys();
  return keys;
}

const std::vector<std::string>& scene_sections() {
  static const std::vector<std::string> s = {"sample",  "beam",        "breaking",
                                             "healing", "contact",     "wall",
                                             "impact",  "integration", "output"};
  return s;
}

const SceneKey* find_scene_key(std::string_view full_name) {
  for (const auto& k : scene_keys())
    if (k.full_name() == full_name) return &k;
  return nullptr;
}

std::string SceneKey::full_name() const { return section.empty() ? name : section + "." + name; }

namespace {
// Shortest text that reads back to v: fixed in [1e-4, 1e6), else scientific ("1.3e9").
std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v) || v == 0 || (std::fabs(v) >= 1e-4 && std::fabs(v) < 1e6))
    return fmt::format("{}", v);
  char buf[64];
  // "1.3e+09"
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string out;
  for (const char* c = buf; c != res.ptr; ++c) {
    out.push_back(*c);
    if (*c != 'e') continue;
    ++c;
    if (*c == '-') out.push_back('-');
    if (*c == '-' || *c == '+') ++c;
    while (c + 1 != res.ptr && *c == '0') ++c;  // drop leading zeros of the exponent
    for (; c != res.ptr; ++c) out.push_back(*c);
    break;
  }
  return out;
}
}  // namespace

std::string SceneKey::rule() const {
  const std::string u = unit.empty() || unit == "1" ? "" : " [" + unit + "]";
  switch (type) {
    case KeyType::boolean:
      return name + " is true or false";
    case KeyType::text:
      return name + " is a string";
    case KeyType::choice: {
      std::string s = name + " is one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s;
    }
    case KeyType::real:
    case KeyType::integer: {
      std::string s;
      if (std::isfinite(lo)) s += number(lo) + (lo_open ? " < " : " <= ");
      s += name;
      if (std::isfinite(hi)) s += (hi_open ? " < " : " <= ") + number(hi);
      s += u;
      if (type == KeyType::real) s += ", finite";
      if (optional) s += " (or absent)";
      return s;
    }
  }
  return name;
}

std::string SceneKey::check(const KeyValue& v) const {
  if (std::holds_alternative<std::monostate>(v)) return optional ? "" : rule();
  switch (type) {
    case KeyType::boolean:
      return std::holds_alternative<bool>(v) ? "" : rule();
    case KeyType::text:
      return std::holds_alternative<std::string>(v) ? "" : rule();
    case KeyType::choice: {
      if (!std::holds_alternative<std::string>(v)) return rule();
      for (const auto& c : choices)
        if (c == std::get<std::string>(v)) return "";
      return rule();
    }
    case KeyType::real:
    case KeyType::integer: {
      double x;
      if (type == KeyType::real && std::holds_alternative<double>(v))
        x = std::get<double>(v);
      else if (type == KeyType::integer && std::holds_alternative<std::int64_t>(v))
        x = static_cast<double>(std::get<std::int64_t>(v));
      else
        return rule();
      const bool ok =
          std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
      return ok ? "" : rule();
    }
  }
  return rule();
}

std::string to_text(const KeyValue& v) {
  struct {
    std::string operator()(std::monostate) const { return "absent"; }
    std::string operator()(double d) const { return number(d); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
  } visit;
  return std::visit(visit, v);
}

Scene default_scene() {
  Scene s;  // the struct defaults are the polypropylene sphere of the letter
  s.name = "default";
  s.healing.healing_time = 0.0;  // bending & healing: perfect shear plasticity
  // the lattice calibrated to polypropylene (E = 1.30 GPa, nu = 0.21, bulk density 900 kg/m^3)
  // on touching bonds by fragsim calibrate --set sample.bonding=touching
  // --target-youngs 1.3e9 --target-poisson 0.21 --target-density 900 --width 12
  // (data-samples/scenes/README.md)
  s.sample.bonding = BondingRule::touching;  // neighbours in contact (gap < 0.5 %), as the letter
  s.beam.law = "timoshenko";
  s.beam.youngs_modulus = 2.80903e9;
  s.beam.shear_modulus = 1.0804e9;
  s.beam.shear_coefficient = 0.981734;
  s.sample.density_kind = DensityKind::bulk;
  s.sample.density = 900.0;  // the sphere's bulk density [kg/m^3], at any N
  return s;
}

}  // namespace fragkit::sim
