// Scene files (TOML): sections and keys mirror the Scene sub-structs exactly
// ([sample] sphere_diameter = 4e-3, [breaking] threshold_bending_deg = 1.0, ...). One
// table-driven registry (scene_keys) drives the parser, the --set overrides, validation
// (Scene::validate), the writer and the documentation, so the four never disagree.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "fragkit/sim/scene.hpp"

namespace fragkit::sim {

/// Value kinds of scene keys. `choice` is a string from SceneKey::choices.
enum class KeyType { real, integer, boolean, text, choice };

/// A key's value; std::monostate = absent (only for optional keys).
using KeyValue = std::variant<std::monostate, double, std::int64_t, bool, std::string>;

/// One scene key: where it lives, its type, range, unit and meaning, and how to read and
/// write it in a Scene.
struct SceneKey {
  std::string section;  ///< TOML section ("" for the top-level key `name`)
  std::string name;     ///< key inside the section
  KeyType type = KeyType::real;
  bool optional = false;  ///< may be absent (e.g. healing.healing_time: absent = brittle)
  double lo = 0, hi = 0;  ///< numeric range [lo, hi] (numbers only)
  bool lo_open = false, hi_open = false;  ///< open ends: lo < v, v < hi
  std::vector<std::string> choices;       ///< allowed strings (choice only)
  std::string unit;  ///< SI unit ("m", "Pa", "deg", "1" for ratios, "" for none)
  std::string doc;   ///< one-line meaning
  std::function<KeyValue(const Scene&)> get;
  std::function<void(Scene&, const KeyValue&)> set;

  /// "section.name" (or "name" for top-level keys).
  std::string full_name() const;
  /// Human-readable rule, e.g. "0 < sphere_diameter [m], finite" or "one of velocity_verlet,
  /// gear5".
  std::string rule() const;
  /// Empty when `v` satisfies the type and range, else the rule it breaks.
  std::string check(const KeyValue& v) const;
};

/// All keys, in documentation order (sections in Scene order).
const std::vector<SceneKey>& scene_keys();
/// The key named "section.name", or nullptr.
const SceneKey* find_scene_key(std::string_view full_name);
/// Section names in order: sample, beam, breaking, healing, contact, wall, impact,
/// integration, output.
const std::vector<std::string>& scene_sections();

/// The embedded default scene: a 4 mm polypropylene sphere (900 kg/m^3, E = 1.3 GPa),
/// N = 2000 (the letter: 24 000, see data-samples/scenes), v0 = 75 m/s, eps_th = 0.02, Theta_th = 1
/// deg, t_h = 0 (bending & healing).
Scene default_scene();

/// Parses scene TOML text. Keys the text omits keep the Scene struct defaults (so an
/// absent healing.healing_time means brittle). `source` names the file in messages.
/// Throws fragkit::Error: (input_file) for TOML syntax errors with line and column;
/// (parameter) for an unknown section or key (listing the allowed ones), a wrong type
/// (naming expected and found), or a value out of range (key, value, rule, line); then
/// validates the whole scene.
Scene parse_scene(std::string_view toml_text, const std::string& source = "<scene>");
/// Reads and parses a scene file; a missing file is fragkit::Error (input_file).
Scene read_scene_file(const std::filesystem::path& path);

/// Applies one "section.key=value" override (value as on a command line: numbers, true/
/// false, a bare or quoted string, "none" to make an optional key absent). Throws
/// fragkit::Error (parameter) naming the assignment for a malformed assignment, an
/// unknown key, a value of the wrong type or out of range.
void apply_override(Scene& scene, std::string_view assignment);

/// The scene as TOML text that parse_scene reads back to the same Scene (absent optional
/// keys become comments). With `with_docs`, each key carries its unit and meaning.
std::string scene_to_toml(const Scene& scene, bool with_docs = true);

/// A plain-text table of every key: name, type, default, range, unit, meaning.
std::string scene_documentation();

/// A key value as text (numbers shortest round-trip, strings quoted, absent as "absent").
std::string to_text(const KeyValue& v);

}  // namespace fragkit::sim
