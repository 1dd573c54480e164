// The run file (HDF5): everything one impact produced, written through a temporary name
// so that a failed run leaves nothing that looks complete. Layout (only what the scene's
// [output] asks for):
//   /scene                      effective scene as TOML text (scene_to_toml)
//   /packing/{position n x 3 [m], radius [m], bonds m x 2}   initial sample
//   /final/particles/{position, velocity n x 3 [m, m/s], orientation n x 4 (w x y z),
//                     angular_velocity n x 3 [rad/s], radius [m], mass [kg], fragment}
//   /final/beams/{pairs m x 2, intact, rest_length [m], heal_count}
//   /fragments                  the fragment table (write_table_group)
//   /time_series/{step, time [s], kinetic_translational, kinetic_rotational, beam_elastic,
//                 contact_elastic, dissipated, broken_beam_energy [J], broken, healed,
//                 wall_force [N]}
//   /bond_log/{time [s], step, pairs k x 2, position k x 3 [m], kind (0 stretch, 1 bend, 2 heal)}
//   /summary                    attributes: every RunSummary field
//   /snapshots                  interval snapshots (output.snapshots; layout in snapshot_xdmf.hpp)
#pragma once

#include <filesystem>
#include <string>

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/simulation.hpp"

namespace fragkit {
class H5Writer;
class H5Reader;
}  // namespace fragkit

namespace fragkit::sim {

/// Writes the run file at `path` (temporary name, renamed when complete). Throws
/// fragkit::Error (output) when the file cannot be written.
void write_run_file(const std::filesystem::path& path, const Scene& scene, const Packing& packing,
                    const RunResult& result);
/// The same into an open file (for tests and for files holding more than one run).
void write_run_groups(fragkit::H5Writer& out, const Scene& scene, const Packing& packing,
                      const RunResult& result);

/// Runs one impact and writes its run file at `path`. With the scene's output.snapshots the
/// file is opened (under its temporary name) before the run and every snapshot is written into
/// /snapshots as it is taken (none is held in memory), then the other groups; after the file
/// is in place, the XDMF temporal collection `snapshot_xdmf_path(path)` is written beside it.
/// Without snapshots this is run_impact + write_run_file. Throws what those throw; a failed
/// run leaves no run file.
RunResult run_impact_to_file(const Scene& scene, const Packing& packing,
                             const std::filesystem::path& path,
                             const RunObserver* observer = nullptr);

/// Reads /summary back. Throws fragkit::Error (input_file) if the file is not a run file.
RunSummary read_run_summary(const fragkit::H5Reader& in);

/// Reads /final back (positions, velocities, orientations, angular velocities, radii, masses,
/// fragment ids, beams). Throws fragkit::Error (input_file) naming the file and dataset when
/// the run file has no /final (the scene's output.final_state was false) or a column is
/// missing or of the wrong length.
FinalState read_final_state(const fragkit::H5Reader& in);

/// What `fragsim info` prints: scene name, particles and beams, fragments, largest and
/// second largest masses (absolute and relative), energies (input, final kinetic, broken,
/// dissipated, energy error), broken/healed beams, steps, time step, run time.
std::string run_file_report(const std::filesystem::path& path);

}  // namespace fragkit::sim
