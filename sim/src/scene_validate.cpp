// Scene::validate(): every key's type and range from the registry (scene_keys), then the
// rules that involve more than one key.
#include <fmt/format.h>

#include "fragkit/error.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/scene_file.hpp"

namespace fragkit::sim {

void Scene::validate() const {
  for (const SceneKey& k : scene_keys()) {
    const KeyValue v = k.get(*this);
    if (const std::string broken = k.check(v); !broken.empty())
      throw Error::parameter("Scene", k.full_name(), to_text(v), broken);
  }
  if (output.snapshots && output.snapshot_interval > integration.max_time)
    throw Error::parameter(
        "Scene", "output.snapshot_interval", output.snapshot_interval,
        fmt::format("snapshot_interval <= integration.max_time = {} [s]", integration.max_time));
  if (integration.time_step && *integration.time_step > integration.max_time)
    throw Error::parameter(
        "Scene", "integration.time_step", *integration.time_step,
        fmt::format("time_step <= integration.max_time = {} [s]", integration.max_time));
}

}  // namespace fragkit::sim
