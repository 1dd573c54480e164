// Checkpoint and restart of one engine: the complete dynamic state in an HDF5 file, so a
// run continued from it is bit-identical to one that never stopped (same thread count).
// Layout: /checkpoint (attribute format = "fragsim-checkpoint", version), the scene text at
// /checkpoint/scene, the engine columns under /checkpoint/engine (Engine::state_snapshot), the
// run loop's progress under /checkpoint/run and the input packing at /packing (both when
// written by run_engine).
#pragma once

#include <filesystem>
#include <optional>

#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim {

/// Writes the engine's state and scene (and, when given, the run loop's progress and the input
/// packing) to `path` through AtomicOutput (a temporary renamed when complete); throws
/// fragkit::Error (output) naming the path on failure.
void write_checkpoint(const Engine& engine, const std::filesystem::path& path,
                      const RunProgress* progress = nullptr, const Packing* packing = nullptr);

/// A fresh engine from a checkpoint: the scene parsed from the stored text, particles of the
/// stored radii, then every stored column restored. Throws fragkit::Error: missing_file for
/// no file, bad_file naming the file (and dataset) for a file that is not a fragsim
/// checkpoint, or whose columns are missing or of the wrong length.
Engine read_checkpoint(const std::filesystem::path& path);

/// Everything a checkpoint holds: the engine, and the run progress and input packing when the
/// run loop wrote it.
struct Restart {
  Engine engine;
  std::optional<RunProgress> progress;
  std::optional<Packing> packing;
};
/// read_checkpoint plus the optional groups (same errors, naming the dataset).
Restart read_restart(const std::filesystem::path& path);

/// Continues the run a checkpoint written by run_engine came from (fragsim run --restart) to
/// its stop rule; bit-identical to the uninterrupted run except wall times. Throws
/// fragkit::Error (bad_file) when the checkpoint holds no run progress or packing.
/// control: further checkpoints (may be nullptr); result.packing is the stored input packing.
struct ResumedRun {
  RunResult result;
  Packing packing;  ///< the input packing of the run (for write_run_file)
  Scene scene;      ///< the run's scene
};
ResumedRun resume_run(const std::filesystem::path& path, const RunObserver* observer = nullptr,
                      const RunControl* control = nullptr);
/// The same on a checkpoint already read from `path` (named in errors).
ResumedRun resume_run(Restart restart, const std::filesystem::path& path,
                      const RunObserver* observer = nullptr, const RunControl* control = nullptr);

}  // namespace fragkit::sim
