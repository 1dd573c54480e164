// ParaView snapshots of a run's final state: an HDF5 file with the particle and beam arrays
// and an XDMF (version 2) file describing them, so that ParaView's Xdmf reader opens the
// .xdmf directly. Particles are a Polyvertex grid with radius [m], velocity [m/s] and
// fragment id; beams are a Polyline grid (2 nodes each) on the same points with their state.
// The same data can be written as VTK XML PolyData (.vtp), which every ParaView reads.
#pragma once

#include <cstdint>
#include <filesystem>

#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim {

/// Beam state written to the snapshot: 0 broken, 1 intact (never healed), 2 intact after healing.
enum class BeamState : std::uint8_t { broken = 0, intact = 1, healed = 2 };

/// Beam states of a final state (one per beam; see BeamState).
std::vector<std::uint8_t> beam_states(const FinalState& s);

/// Writes `xdmf_path` and, beside it, the HDF5 data file (same stem, ".h5"), each atomically.
/// HDF5 layout: particles/position (N x 3) [m], particles/velocity (N x 3) [m/s],
/// particles/radius [m], particles/fragment, beams/connectivity (M x 2, 0-based particle
/// indices), beams/state (BeamState), beams/heal_count. Throws fragkit::Error (data) when the
/// final state is empty or its columns have different lengths, naming the column.
void write_final_state_xdmf(const FinalState& state, const std::filesystem::path& xdmf_path);

/// The same final state as two VTK XML PolyData files that ParaView (and VTK) open:
/// `<stem>_particles.vtp` (one vertex per particle; point data radius [m], velocity [m/s],
/// fragment) and `<stem>_beams.vtp` (one line per beam on the particle points; cell data
/// state (BeamState) and heal_count). `stem` is a path without extension; each file is
/// written atomically. Throws fragkit::Error (data) like write_final_state_xdmf.
void write_final_state_vtp(const FinalState& state, const std::filesystem::path& stem);

}  // namespace fragkit::sim
