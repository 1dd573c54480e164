#include "scene_options.hpp"

#include <cmath>
#include <cstdlib>

#include "fragkit/error.hpp"
#include "fragkit/sim/scene_file.hpp"

namespace fragkit::sim {

void add_scene_options(CLI::App* c, SceneOptions& o) {
  c->add_option("scene", o.scene_file, "Scene TOML file (default: the embedded default scene)");
  c->add_option("--set", o.sets, "Override a scene key: section.key=value (repeatable)");
  c->add_option("--packing-unit", o.packing_unit,
                "Length unit of a text sample.packing_file: m, cm, mm, um or metres per unit (sets "
                "sample.packing_length_unit)");
  c->add_option("--bonds", o.bond_file,
                "Bond list 'i j [tag]' for sample.packing_file (sets sample.bond_file)");
}

double length_unit(const std::string& u) {
  if (u == "m") return 1.0;
  if (u == "cm") return 1e-2;
  if (u == "mm") return 1e-3;
  if (u == "um") return 1e-6;
  char* end = nullptr;
  const double v = std::strtod(u.c_str(), &end);
  if (end == u.c_str() || *end != '\0' || !(v > 0) || !std::isfinite(v))
    throw Error::parameter("fragsim", "--packing-unit", u,
                           "m, cm, mm, um or a number of metres > 0");
  return v;
}

Scene load_scene(const SceneOptions& o, const std::function<void(Scene&)>& adjust) {
  Scene s = o.scene_file.empty() ? default_scene() : read_scene_file(o.scene_file);
  for (const auto& a : o.sets) apply_override(s, a);
  if (!o.packing_unit.empty()) s.sample.packing_length_unit = length_unit(o.packing_unit);
  if (!o.bond_file.empty()) s.sample.bond_file = o.bond_file;
  if (adjust) adjust(s);
  s.validate();
  return s;
}

}  // namespace fragkit::sim
