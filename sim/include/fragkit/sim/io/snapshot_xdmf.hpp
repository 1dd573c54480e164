// ParaView snapshots of a run's final state: an HDF5 file with the particle and beam arrays
// and an XDMF (version 2) file describing them, so that ParaView's Xdmf reader opens the
// .xdmf directly. Particles are a Polyvertex grid with radius [m], velocity [m/s] and
// fragment id; beams are a Polyline grid (2 nodes each) on the same points with their state.
// The same data can be written as VTK XML PolyData (.vtp), which every ParaView reads.
// Interval snapshots (scene output.snapshots) go into the run file under /snapshots as they
// are taken (SnapshotRecorder), with one XDMF temporal collection beside it that ParaView
// plays as a time series (write_snapshot_series_xdmf).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/sim/simulation.hpp"

namespace fragkit {
class H5Writer;
class H5Reader;
}  // namespace fragkit

namespace fragkit::sim {

/// Beam state written to the snapshot: 0 broken, 1 intact (never healed), 2 intact after healing.
enum class BeamState : std::uint8_t { broken = 0, intact = 1, healed = 2 };

/// Beam states of a final state (one per beam; see BeamState).
std::vector<std::uint8_t> beam_states(const FinalState& s);

/// Writes `xdmf_path` and, beside it, the HDF5 data file (same stem, ".h5"), each atomically.
/// HDF5 layout: particles/position (N x 3) [m], particles/velocity (N x 3) [m/s],
/// particles/radius [m], particles/fragment, particles/vertex (0 ... N - 1: the Polyvertex
/// connectivity, without which Xdmf3 readers make no cells), beams/connectivity (M x 2, 0-based
/// particle indices), beams/state (BeamState), beams/heal_count. Throws fragkit::Error (data) when
/// the final state is empty or its columns have different lengths, naming the column.
void write_final_state_xdmf(const FinalState& state, const std::filesystem::path& xdmf_path);

/// The same final state as two VTK XML PolyData files that ParaView (and VTK) open:
/// `<stem>_particles.vtp` (one vertex per particle; point data radius [m], velocity [m/s],
/// fragment) and `<stem>_beams.vtp` (one line per beam on the particle points; cell data
/// state (BeamState) and heal_count). `stem` is a path without extension; each file is
/// written atomically. Throws fragkit::Error (data) like write_final_state_xdmf.
void write_final_state_vtp(const FinalState& state, const std::filesystem::path& stem);

/// Group of the interval snapshots in a run file. Layout:
///   /snapshots/radius (n) [m], vertex (n: 0 ... n-1, the particles' Polyvertex connectivity)
///                                                   written with the first snapshot
///   /snapshots/NNNN/{position n x 3 [m], velocity n x 3 [m/s], fragment (n),
///                    beam_state (m, BeamState)}     NNNN = index, 4 digits or more
///   /snapshots/NNNN/beam_pairs (m x 2)              only when m differs from the last written
///   pairs /snapshots/{time [s], step, fragments, beams, pairs_index}  one entry per snapshot,
///   written
///                    by finish(); pairs_index = the snapshot whose beam_pairs it uses
///   attributes count, particles, state ("0 broken, 1 intact, 2 intact after healing")
inline constexpr const char* kSnapshotGroup = "snapshots";

/// Writes snapshots into an open (run) file as they are taken: nothing is kept in memory but
/// one index entry per snapshot. Use sink() as RunControl::snapshot_sink, then finish().
class SnapshotRecorder {
 public:
  explicit SnapshotRecorder(fragkit::H5Writer& out);
  /// Writes one snapshot. Throws fragkit::Error (data) when its particle count differs from the
  /// first snapshot's or its columns disagree in length; (output) from the HDF5 writer.
  void record(const Snapshot& s);
  /// A SnapshotSink calling record() (the recorder must outlive the run).
  SnapshotSink sink();
  /// Writes the index datasets and attributes. Call once, after the run.
  void finish();
  std::size_t count() const { return time_.size(); }  ///< snapshots recorded so far

 private:
  fragkit::H5Writer& out_;
  std::size_t particles_ = 0;
  std::vector<double> time_;
  std::vector<std::int64_t> step_, fragments_, beams_, pairs_index_;
  std::int64_t last_pairs_ = -1;        // snapshot holding the current beam_pairs
  std::int64_t last_pairs_beams_ = -1;  // its beam count
};

/// The name of a snapshot dataset: "snapshots/0007/position" for (7, "position").
std::string snapshot_dataset(std::int64_t index, const std::string& name);

/// Snapshot `index` of a run file as a FinalState: x, y, z [m], vx, vy, vz [m/s], radius [m],
/// fragment filled; mass [kg] proportional to radius^3 (one density per sample) scaled so the
/// masses sum to 1; orientations, angular velocities and beams left empty. *time receives the
/// snapshot's simulated time [s] when not null. Throws fragkit::Error: (input_file) naming the
/// file when it holds no snapshots, (parameter) when index is not in [0, count - 1].
FinalState read_snapshot_state(const fragkit::H5Reader& in, std::int64_t index,
                               double* time = nullptr);

/// `<run file stem>_snapshots.xdmf` beside the run file.
std::filesystem::path snapshot_xdmf_path(const std::filesystem::path& run_file);

/// Writes `xdmf_path` (atomically): one XDMF temporal collection of the particles (Polyvertex
/// grids with radius [m], velocity [m/s], fragment) and one of the beams (Polyline grids on the
/// same points with state 0 broken, 1 intact, 2 healed), one grid per snapshot at its time [s],
/// every DataItem referring to the run file's /snapshots datasets by the run file's name
/// relative to the XDMF file's folder. Reads the index from `run_file`; throws fragkit::Error
/// (input_file) naming the run file when it holds no /snapshots.
void write_snapshot_series_xdmf(const std::filesystem::path& xdmf_path,
                                const std::filesystem::path& run_file);

}  // namespace fragkit::sim
