#include "fragkit/sim/io/snapshot_xdmf.hpp"

#include <fmt/format.h>

#include <fstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"

namespace fragkit::sim {

namespace {

// One XDMF DataItem pointing at an HDF5 dataset ("file.h5:/group/dataset").
std::string data_item(const std::string& file, const std::string& ds, const char* type,
                      int precision, std::size_t rows, std::size_t cols) {
  const std::string dims = cols > 1 ? fmt::format("{} {}", rows, cols) : fmt::format("{}", rows);
  return fmt::format(
      "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" "
      "Format=\"HDF\">{}:/{}</DataItem>",
      dims, type, precision, file, ds);
}

// 0, 1, ..., n - 1: the connectivity of a Polyvertex topology. Xdmf3 (ParaView's default
// Xdmf3ReaderS) makes no cells from a Polyvertex without it, so nothing would be drawn.
std::vector<std::int32_t> vertex_ids(std::size_t n) {
  std::vector<std::int32_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::int32_t>(i);
  return v;
}

void check_size(std::size_t got, std::size_t want, const char* column) {
  if (got != want)
    throw Error::data("snapshot", fmt::format("final state column {} has {} entries, expected {}",
                                              column, got, want));
}

}  // namespace

std::vector<std::uint8_t> beam_states(const FinalState& s) {
  std::vector<std::uint8_t> out(s.beam_i.size());
  for (std::size_t b = 0; b < out.size(); ++b) {
    const bool healed = b < s.beam_heal_count.size() && s.beam_heal_count[b] > 0;
    out[b] = static_cast<std::uint8_t>(
        !s.beam_intact[b] ? BeamState::broken : (healed ? BeamState::healed : BeamState::intact));
  }
  return out;
}

namespace {

void check_state(const FinalState& s) {
  const std::size_t n = s.x.size(), m = s.beam_i.size();
  if (n == 0)
    throw Error::data("snapshot", "the run kept no final state (output.final_state = false?)");
  check_size(s.y.size(), n, "y");
  check_size(s.z.size(), n, "z");
  check_size(s.vx.size(), n, "vx");
  check_size(s.vy.size(), n, "vy");
  check_size(s.vz.size(), n, "vz");
  check_size(s.radius.size(), n, "radius");
  check_size(s.fragment.size(), n, "fragment");
  check_size(s.beam_j.size(), m, "beam_j");
  check_size(s.beam_intact.size(), m, "beam_intact");
  if (!s.beam_heal_count.empty()) check_size(s.beam_heal_count.size(), m, "beam_heal_count");
  for (std::size_t b = 0; b < m; ++b)
    if (s.beam_i[b] < 0 || s.beam_j[b] < 0 || static_cast<std::size_t>(s.beam_i[b]) >= n ||
        static_cast<std::size_t>(s.beam_j[b]) >= n)
      throw Error::data("snapshot",
                        fmt::format("beam {} joins particles {} and {}, but there are {} particles",
                                    b, s.beam_i[b], s.beam_j[b], n));
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, text, "snapshot");
}

template <class F>
std::string ascii(std::size_t count, F value) {
  std::string t;
  for (std::size_t i = 0; i < count; ++i) t += fmt::format("{}{}", i % 12 ? " " : "\n", value(i));
  return t + "\n";
}

}  // namespace

void write_final_state_vtp(const FinalState& s, const std::filesystem::path& stem) {
  check_state(s);
  const std::size_t n = s.x.size(), m = s.beam_i.size();
  auto points = [&] {
    return "   <Points>\n    <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
           "format=\"ascii\">" +
           ascii(3 * n,
                 [&](std::size_t k) {
                   const std::size_t i = k / 3;
                   return k % 3 == 0 ? s.x[i] : (k % 3 == 1 ? s.y[i] : s.z[i]);
                 }) +
           "    </DataArray>\n   </Points>\n";
  };
  const char* head =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n <PolyData>\n";
  const char* tail = "  </Piece>\n </PolyData>\n</VTKFile>\n";

  std::string p = head;
  p += fmt::format(
      "  <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" "
      "NumberOfPolys=\"0\">\n",
      n, n);
  p += "   <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  p += "    <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">" +
       ascii(n, [&](std::size_t i) { return s.radius[i]; }) + "    </DataArray>\n";
  p += "    <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
       "format=\"ascii\">" +
       ascii(3 * n,
             [&](std::size_t k) {
               const std::size_t i = k / 3;
               return k % 3 == 0 ? s.vx[i] : (k % 3 == 1 ? s.vy[i] : s.vz[i]);
             }) +
       "    </DataArray>\n";
  p += "    <DataArray type=\"Int64\" Name=\"fragment\" format=\"ascii\">" +
       ascii(n, [&](std::size_t i) { return s.fragment[i]; }) +
       "    </DataArray>\n   </PointData>\n";
  p += points();
  p += "   <Verts>\n    <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">" +
       ascii(n, [](std::size_t i) { return i; }) + "    </DataArray>\n";
  p += "    <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">" +
       ascii(n, [](std::size_t i) { return i + 1; }) + "    </DataArray>\n   </Verts>\n";
  p += tail;

  const auto state = beam_states(s);
  std::string b = head;
  b += fmt::format(
      "  <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" "
      "NumberOfStrips=\"0\" "
      "NumberOfPolys=\"0\">\n",
      n, m);
  b += "   <CellData Scalars=\"state\">\n";
  b += "    <DataArray type=\"UInt8\" Name=\"state\" format=\"ascii\">" +
       ascii(m, [&](std::size_t k) { return static_cast<int>(state[k]); }) + "    </DataArray>\n";
  b += "    <DataArray type=\"Int32\" Name=\"heal_count\" format=\"ascii\">" +
       ascii(
           m,
           [&](std::size_t k) { return k < s.beam_heal_count.size() ? s.beam_heal_count[k] : 0; }) +
       "    </DataArray>\n   </CellData>\n";
  b += points();
  b += "   <Lines>\n    <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">" +
       ascii(2 * m, [&](std::size_t k) { return k % 2 ? s.beam_j[k / 2] : s.beam_i[k / 2]; }) +
       "    </DataArray>\n";
  b += "    <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">" +
       ascii(m, [](std::size_t k) { return 2 * (k + 1); }) + "    </DataArray>\n   </Lines>\n";
  b += tail;

  write_file(std::filesystem::path(stem.string() + "_particles.vtp"), p);
  write_file(std::filesystem::path(stem.string() + "_beams.vtp"), b);
}

void write_final_state_xdmf(const FinalState& s, const std::filesystem::path& xdmf_path) {
  check_state(s);
  const std::size_t n = s.x.size(), m = s.beam_i.size();

  auto h5_path = xdmf_path;
  h5_path.replace_extension(".h5");
  const std::string h5_name = h5_path.filename().string();

  std::vector<double> pos(3 * n), vel(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    pos[3 * i] = s.x[i], pos[3 * i + 1] = s.y[i], pos[3 * i + 2] = s.z[i];
    vel[3 * i] = s.vx[i], vel[3 * i + 1] = s.vy[i], vel[3 * i + 2] = s.vz[i];
  }
  std::vector<std::int32_t> conn(2 * m);
  for (std::size_t b = 0; b < m; ++b) conn[2 * b] = s.beam_i[b], conn[2 * b + 1] = s.beam_j[b];
  std::vector<std::int32_t> heal(m, 0);
  for (std::size_t b = 0; b < s.beam_heal_count.size(); ++b) heal[b] = s.beam_heal_count[b];

  AtomicOutput h5_out(h5_path);
  {
    H5Writer w(h5_out.temp_path());
    w.write("particles/position", pos, {n, 3});
    w.write("particles/velocity", vel, {n, 3});
    w.write("particles/radius", s.radius);
    w.write("particles/fragment", s.fragment);
    w.write("particles/vertex", vertex_ids(n));
    w.write("beams/connectivity", conn, {m, 2});
    w.write("beams/state", beam_states(s));
    w.write("beams/heal_count", heal);
    w.attribute("/beams", "state", std::string("0 broken, 1 intact, 2 intact after healing"));
    w.close();
  }

  auto item = [&](const char* ds, const char* type, int precision, std::size_t rows,
                  std::size_t cols) { return data_item(h5_name, ds, type, precision, rows, cols); };
  std::string x;
  x += "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n "
       "<Domain>\n";
  x += "  <Grid Name=\"particles\" GridType=\"Uniform\">\n";
  x += fmt::format(
      "   <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\">\n   "
      " {}\n"
      "   </Topology>\n",
      n, item("particles/vertex", "Int", 4, n, 1));
  x += fmt::format("   <Geometry GeometryType=\"XYZ\">\n    {}\n   </Geometry>\n",
                   item("particles/position", "Float", 8, n, 3));
  x += fmt::format(
      "   <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n    {}\n   "
      "</Attribute>\n",
      item("particles/radius", "Float", 8, n, 1));
  x += fmt::format(
      "   <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n    {}\n   "
      "</Attribute>\n",
      item("particles/velocity", "Float", 8, n, 3));
  x += fmt::format(
      "   <Attribute Name=\"fragment\" AttributeType=\"Scalar\" Center=\"Node\">\n    {}\n   "
      "</Attribute>\n",
      item("particles/fragment", "Int", 8, n, 1));
  x += "  </Grid>\n";
  if (m > 0) {
    x += "  <Grid Name=\"beams\" GridType=\"Uniform\">\n";
    x += fmt::format(
        "   <Topology TopologyType=\"Polyline\" NumberOfElements=\"{}\" NodesPerElement=\"2\">\n   "
        " {}\n"
        "   </Topology>\n",
        m, item("beams/connectivity", "Int", 4, m, 2));
    x += fmt::format("   <Geometry GeometryType=\"XYZ\">\n    {}\n   </Geometry>\n",
                     item("particles/position", "Float", 8, n, 3));
    x += fmt::format(
        "   <Attribute Name=\"state\" AttributeType=\"Scalar\" Center=\"Cell\">\n    {}\n   "
        "</Attribute>\n",
        item("beams/state", "UChar", 1, m, 1));
    x += fmt::format(
        "   <Attribute Name=\"heal_count\" AttributeType=\"Scalar\" Center=\"Cell\">\n    {}\n   "
        "</Attribute>\n",
        item("beams/heal_count", "Int", 4, m, 1));
    x += "  </Grid>\n";
  }
  x += " </Domain>\n</Xdmf>\n";
  AtomicOutput xdmf_out(xdmf_path);
  {
    std::ofstream os(xdmf_out.temp_path(), std::ios::binary);
    os << x;
    os.close();
    if (!os) throw Error::output("snapshot", xdmf_path, "write failed");
  }
  h5_out.commit();
  xdmf_out.commit();
}

}  // namespace fragkit::sim

namespace fragkit::sim {

std::string snapshot_dataset(std::int64_t index, const std::string& name) {
  return fmt::format("{}/{:04d}/{}", kSnapshotGroup, index, name);
}

std::filesystem::path snapshot_xdmf_path(const std::filesystem::path& run_file) {
  auto p = run_file;
  p.replace_filename(run_file.stem().string() + "_snapshots.xdmf");
  return p;
}

SnapshotRecorder::SnapshotRecorder(H5Writer& out) : out_(out) {}

SnapshotSink SnapshotRecorder::sink() {
  return [this](const Snapshot& s) { record(s); };
}

void SnapshotRecorder::record(const Snapshot& s) {
  const std::size_t n = s.radius.size(), m = s.beam_state.size();
  if (time_.empty()) particles_ = n;
  if (n != particles_)
    throw Error::data("snapshot", fmt::format("snapshot {} has {} particles, the first had {}",
                                              s.index, n, particles_));
  if (s.position.size() != 3 * n || s.velocity.size() != 3 * n || s.fragment.size() != n ||
      s.beam_pairs.size() != 2 * m)
    throw Error::data(
        "snapshot",
        fmt::format("snapshot {}: columns of different lengths (position {}, velocity {}, "
                    "fragment {} for {} particles; beam_pairs {} for {} beams)",
                    s.index, s.position.size(), s.velocity.size(), s.fragment.size(), n,
                    s.beam_pairs.size(), m));
  const auto index = static_cast<std::int64_t>(time_.size());
  if (index == 0) {
    out_.write(std::string(kSnapshotGroup) + "/radius", std::span<const double>(s.radius));
    const auto ids = vertex_ids(n);
    out_.write(std::string(kSnapshotGroup) + "/vertex", std::span<const std::int32_t>(ids));
  }
  out_.write(snapshot_dataset(index, "position"), std::span<const double>(s.position), {n, 3});
  out_.write(snapshot_dataset(index, "velocity"), std::span<const double>(s.velocity), {n, 3});
  out_.write(snapshot_dataset(index, "fragment"), std::span<const std::int64_t>(s.fragment));
  out_.write(snapshot_dataset(index, "beam_state"), std::span<const std::uint8_t>(s.beam_state));
  // Beams are only ever appended (healing of never-bonded pairs), so the pairs change only
  // with the count: write them again only then.
  if (static_cast<std::int64_t>(m) != last_pairs_beams_) {
    out_.write(snapshot_dataset(index, "beam_pairs"), std::span<const std::int32_t>(s.beam_pairs),
               {m, 2});
    last_pairs_ = index;
    last_pairs_beams_ = static_cast<std::int64_t>(m);
  }
  time_.push_back(s.time);
  step_.push_back(s.step);
  fragments_.push_back(s.fragments);
  beams_.push_back(static_cast<std::int64_t>(m));
  pairs_index_.push_back(last_pairs_);
}

void SnapshotRecorder::finish() {
  const std::string g = kSnapshotGroup;
  out_.write(g + "/time", std::span<const double>(time_));
  out_.write(g + "/step", std::span<const std::int64_t>(step_));
  out_.write(g + "/fragments", std::span<const std::int64_t>(fragments_));
  out_.write(g + "/beams", std::span<const std::int64_t>(beams_));
  out_.write(g + "/pairs_index", std::span<const std::int64_t>(pairs_index_));
  out_.attribute(g, "count", static_cast<std::int64_t>(time_.size()));
  out_.attribute(g, "particles", static_cast<std::int64_t>(particles_));
  out_.attribute(g, "state", std::string("0 broken, 1 intact, 2 intact after healing"));
}

FinalState read_snapshot_state(const H5Reader& in, std::int64_t index, double* time) {
  const std::string g = kSnapshotGroup;
  if (!in.has(g + "/time"))
    throw Error::bad_file(
        "snapshot", in.path(),
        "no interval snapshots (/snapshots/time; scene output.snapshots = false?)");
  const auto times = in.read_doubles(g + "/time");
  const auto count = static_cast<std::int64_t>(times.size());
  if (index < 0 || index >= count)
    throw Error::parameter(
        "fragsim", "--snapshot", std::to_string(index),  // what the user typed
        fmt::format("in [0, {}] (the run file holds {} snapshots)", count - 1, count));
  const auto pos = in.read_doubles(snapshot_dataset(index, "position"));
  const auto vel = in.read_doubles(snapshot_dataset(index, "velocity"));
  FinalState f;
  f.radius = in.read_doubles(g + "/radius");
  f.fragment = in.read_ints(snapshot_dataset(index, "fragment"));
  const std::size_t n = f.radius.size();
  if (pos.size() != 3 * n || vel.size() != 3 * n || f.fragment.size() != n)
    throw Error::bad_file("snapshot", in.path(),
                          fmt::format("snapshot {} does not hold {} particles", index, n));
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    f.x.push_back(pos[3 * i]), f.y.push_back(pos[3 * i + 1]), f.z.push_back(pos[3 * i + 2]);
    f.vx.push_back(vel[3 * i]), f.vy.push_back(vel[3 * i + 1]), f.vz.push_back(vel[3 * i + 2]);
    f.mass.push_back(f.radius[i] * f.radius[i] * f.radius[i]);
    total += f.mass.back();
  }
  for (double& m : f.mass) m /= total;
  if (time) *time = times[static_cast<std::size_t>(index)];
  return f;
}

void write_snapshot_series_xdmf(const std::filesystem::path& xdmf_path,
                                const std::filesystem::path& run_file) {
  const std::string g = kSnapshotGroup;
  const H5Reader in(run_file);
  if (!in.has(g + "/time"))
    throw Error::bad_file(
        "snapshot", run_file,
        "no interval snapshots (/snapshots/time; scene output.snapshots = false?)");
  const auto time = in.read_doubles(g + "/time");
  const auto beams = in.read_ints(g + "/beams");
  const auto pairs = in.read_ints(g + "/pairs_index");
  const std::size_t n = static_cast<std::size_t>(in.attribute_int(g, "particles").value_or(0));
  if (beams.size() != time.size() || pairs.size() != time.size())
    throw Error::bad_file("snapshot", run_file,
                          "/snapshots/time, beams and pairs_index differ in length");
  const std::string file =
      std::filesystem::proximate(std::filesystem::absolute(run_file),
                                 std::filesystem::absolute(xdmf_path).parent_path())
          .string();
  // Polyvertex connectivity: /snapshots/vertex (run files written before it existed: inline ids)
  std::string vertices;
  if (in.has(g + "/vertex")) {
    vertices = data_item(file, g + "/vertex", "Int", 4, n, 1);
  } else {
    vertices = fmt::format(
        "<DataItem Dimensions=\"{}\" NumberType=\"Int\" Precision=\"4\" Format=\"XML\">", n);
    for (std::size_t i = 0; i < n; ++i) vertices += fmt::format("{}{}", i ? " " : "", i);
    vertices += "</DataItem>";
  }

  std::string parts, lines;
  for (std::size_t k = 0; k < time.size(); ++k) {
    const auto idx = static_cast<std::int64_t>(k);
    const auto m = static_cast<std::size_t>(beams[k]);
    const std::string geometry =
        fmt::format("    <Geometry GeometryType=\"XYZ\">\n     {}\n    </Geometry>\n",
                    data_item(file, snapshot_dataset(idx, "position"), "Float", 8, n, 3));
    auto attribute = [](const char* name, const char* type, const char* centre,
                        const std::string& item) {
      return fmt::format(
          "    <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n     {}\n    "
          "</Attribute>\n",
          name, type, centre, item);
    };
    const std::string time_tag = fmt::format("    <Time Value=\"{:.17g}\"/>\n", time[k]);
    parts +=
        fmt::format("   <Grid Name=\"particles_{:04d}\" GridType=\"Uniform\">\n", k) + time_tag;
    parts += fmt::format(
        "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\">\n"
        "     {}\n    </Topology>\n",
        n, vertices);
    parts += geometry;
    parts +=
        attribute("radius", "Scalar", "Node", data_item(file, g + "/radius", "Float", 8, n, 1));
    parts += attribute("velocity", "Vector", "Node",
                       data_item(file, snapshot_dataset(idx, "velocity"), "Float", 8, n, 3));
    parts += attribute("fragment", "Scalar", "Node",
                       data_item(file, snapshot_dataset(idx, "fragment"), "Int", 8, n, 1));
    parts += "   </Grid>\n";
    if (m == 0) continue;
    lines += fmt::format("   <Grid Name=\"beams_{:04d}\" GridType=\"Uniform\">\n", k) + time_tag;
    lines += fmt::format(
        "    <Topology TopologyType=\"Polyline\" NumberOfElements=\"{}\" NodesPerElement=\"2\">\n  "
        "   {}\n"
        "    </Topology>\n",
        m, data_item(file, snapshot_dataset(pairs[k], "beam_pairs"), "Int", 4, m, 2));
    lines += geometry;
    lines += attribute("state", "Scalar", "Cell",
                       data_item(file, snapshot_dataset(idx, "beam_state"), "UChar", 1, m, 1));
    lines += "   </Grid>\n";
  }
  std::string x =
      "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n "
      "<Domain>\n";
  x += "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" + parts +
       "  </Grid>\n";
  if (!lines.empty())
    x += "  <Grid Name=\"beams\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" + lines +
         "  </Grid>\n";
  x += " </Domain>\n</Xdmf>\n";
  write_file(xdmf_path, x);
}

}  // namespace fragkit::sim
