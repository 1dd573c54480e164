// The scene options every fragsim subcommand that takes a scene shares: the scene file,
// `--set section.key=value`, `--packing-unit` and `--bonds`, and the one sequence that turns
// them into a validated Scene (file or embedded default, overrides, shorthands, validate).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fragkit/sim/scene.hpp"

namespace fragkit::sim {

struct SceneOptions {
  std::string scene_file;  ///< empty: the embedded default scene
  std::vector<std::string> sets;
  std::string packing_unit;  ///< empty: keep the scene's sample.packing_length_unit
  std::string bond_file;     ///< empty: keep the scene's sample.bond_file
};

/// Adds the positional `scene`, `--set`, `--packing-unit` and `--bonds` to `c`.
void add_scene_options(CLI::App* c, SceneOptions& o);

/// "m", "cm", "mm", "um" or a number of metres per file unit (--packing-unit); throws
/// fragkit::Error naming --packing-unit and the value otherwise.
double length_unit(const std::string& u);

/// The scene of `o`: the file (or the default), every --set in order, the two shorthands
/// (recorded as scene keys, so run files hold them), then `adjust` (a subcommand's own
/// shorthands, e.g. precision's --velocity), then Scene::validate().
Scene load_scene(const SceneOptions& o, const std::function<void(Scene&)>& adjust = {});

}  // namespace fragkit::sim
