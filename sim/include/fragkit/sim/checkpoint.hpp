// Checkpoint and restart of one engine: the complete dynamic state in an HDF5 file, so a
// run continued from it is bit-identical to one that never stopped (same thread count).
// Layout: /checkpoint (attribute format = "fragsim-checkpoint", version), the scene text at
// /checkpoint/scene, the engine columns under /checkpoint/engine (Engine::save_state).
#pragma once

#include <filesystem>

#include "fragkit/sim/engine.hpp"

namespace fragkit::sim {

/// Writes the engine's state and scene to `path` through AtomicOutput (a temporary renamed
/// when complete); throws fragkit::Error (output) naming the path on failure.
void write_checkpoint(const Engine& engine, const std::filesystem::path& path);

/// A fresh engine from a checkpoint: the scene parsed from the stored text, particles of the
/// stored radii, then every stored column restored. Throws fragkit::Error: missing_file for
/// no file, bad_file naming the file (and dataset) for a file that is not a fragsim
/// checkpoint, or whose columns are missing or of the wrong length.
Engine read_checkpoint(const std::filesystem::path& path);

}  // namespace fragkit::sim
