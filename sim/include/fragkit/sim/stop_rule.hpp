// The stop rule of an impact run, paper: stop after quiet_steps consecutive steps without
// a beam breaking (healing counts as activity too) once the sphere has hit the wall.
// Steps of the loading phase (some particle on the wall and the sample's total momentum
// still towards it) do not count: in the tension limit no beam breaks while the contact
// zone is compressed, and counting them ended runs before any crack formed. After the
// loading phase steps count whether or not debris still lies on the wall (fragments that
// slide along the wall in shear-plastic breakup would otherwise keep a run going to
// max_time). The wall is the only external force and pushes along +z, so the total
// momentum p_z only grows: the rule needs no state beyond the counter.
#pragma once

#include <cstdint>

namespace fragkit::sim {

/// The quiet-step counter after one step. event: a beam broke or healed in the step;
/// on_wall: some particle overlaps the wall; momentum_z: total momentum sum m v_z of the
/// sample after the step [kg m/s] (only read when on_wall).
inline std::int64_t next_quiet_count(std::int64_t quiet, bool event, bool on_wall,
                                     double momentum_z) {
  if (event) return 0;
  if (on_wall && momentum_z < 0.0) return 0;  // loading phase
  return quiet + 1;
}

}  // namespace fragkit::sim
