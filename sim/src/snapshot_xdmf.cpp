#include "fragkit/sim/snapshot_xdmf.hpp"

#include <fmt/format.h>

#include <fstream>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"

namespace fragkit::sim {

namespace {

void check_size(std::size_t got, std::size_t want, const char* column) {
  if (got != want)
    throw Error::data("snapshot", fmt::format("final state column {} has {} entries, expected {}", column, got, want));
}

}  // namespace

std::vector<std::uint8_t> beam_states(const FinalState& s) {
  std::vector<std::uint8_t> out(s.beam_i.size());
  for (std::size_t b = 0; b < out.size(); ++b) {
    const bool healed = b < s.beam_heal_count.size() && s.beam_heal_count[b] > 0;
    out[b] = static_cast<std::uint8_t>(!s.beam_intact[b] ? BeamState::broken
                                                          : (healed ? BeamState::healed : BeamState::intact));
  }
  return out;
}

namespace {

void check_state(const FinalState& s) {
  const std::size_t n = s.x.size(), m = s.beam_i.size();
  if (n == 0) throw Error::data("snapshot", "the run kept no final state (output.final_state = false?)");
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
      throw Error::data("snapshot", fmt::format("beam {} joins particles {} and {}, but there are {} particles", b,
                                                s.beam_i[b], s.beam_j[b], n));
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  AtomicOutput out(path);
  {
    std::ofstream os(out.temp_path(), std::ios::binary);
    os << text;
    os.close();
    if (!os) throw Error::output("snapshot", path, "write failed");
  }
  out.commit();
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
    return "   <Points>\n    <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">" +
           ascii(3 * n, [&](std::size_t k) {
             const std::size_t i = k / 3;
             return k % 3 == 0 ? s.x[i] : (k % 3 == 1 ? s.y[i] : s.z[i]);
           }) +
           "    </DataArray>\n   </Points>\n";
  };
  const char* head = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n <PolyData>\n";
  const char* tail = "  </Piece>\n </PolyData>\n</VTKFile>\n";

  std::string p = head;
  p += fmt::format("  <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                   "NumberOfPolys=\"0\">\n",
                   n, n);
  p += "   <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  p += "    <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">" +
       ascii(n, [&](std::size_t i) { return s.radius[i]; }) + "    </DataArray>\n";
  p += "    <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">" +
       ascii(3 * n, [&](std::size_t k) {
         const std::size_t i = k / 3;
         return k % 3 == 0 ? s.vx[i] : (k % 3 == 1 ? s.vy[i] : s.vz[i]);
       }) +
       "    </DataArray>\n";
  p += "    <DataArray type=\"Int64\" Name=\"fragment\" format=\"ascii\">" +
       ascii(n, [&](std::size_t i) { return s.fragment[i]; }) + "    </DataArray>\n   </PointData>\n";
  p += points();
  p += "   <Verts>\n    <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">" +
       ascii(n, [](std::size_t i) { return i; }) + "    </DataArray>\n";
  p += "    <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">" +
       ascii(n, [](std::size_t i) { return i + 1; }) + "    </DataArray>\n   </Verts>\n";
  p += tail;

  const auto state = beam_states(s);
  std::string b = head;
  b += fmt::format("  <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" "
                   "NumberOfPolys=\"0\">\n",
                   n, m);
  b += "   <CellData Scalars=\"state\">\n";
  b += "    <DataArray type=\"UInt8\" Name=\"state\" format=\"ascii\">" +
       ascii(m, [&](std::size_t k) { return static_cast<int>(state[k]); }) + "    </DataArray>\n";
  b += "    <DataArray type=\"Int32\" Name=\"heal_count\" format=\"ascii\">" +
       ascii(m, [&](std::size_t k) { return k < s.beam_heal_count.size() ? s.beam_heal_count[k] : 0; }) +
       "    </DataArray>\n   </CellData>\n";
  b += points();
  b += "   <Lines>\n    <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">" +
       ascii(2 * m, [&](std::size_t k) { return k % 2 ? s.beam_j[k / 2] : s.beam_i[k / 2]; }) + "    </DataArray>\n";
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
    w.write("beams/connectivity", conn, {m, 2});
    w.write("beams/state", beam_states(s));
    w.write("beams/heal_count", heal);
    w.attribute("/beams", "state", std::string("0 broken, 1 intact, 2 intact after healing"));
    w.close();
  }

  auto item = [&](const char* ds, const char* type, int precision, std::size_t rows, std::size_t cols) {
    const std::string dims = cols > 1 ? fmt::format("{} {}", rows, cols) : fmt::format("{}", rows);
    return fmt::format(
        "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:/{}</DataItem>", dims,
        type, precision, h5_name, ds);
  };
  std::string x;
  x += "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n";
  x += "  <Grid Name=\"particles\" GridType=\"Uniform\">\n";
  x += fmt::format("   <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n", n);
  x += fmt::format("   <Geometry GeometryType=\"XYZ\">\n    {}\n   </Geometry>\n",
                   item("particles/position", "Float", 8, n, 3));
  x += fmt::format("   <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n    {}\n   </Attribute>\n",
                   item("particles/radius", "Float", 8, n, 1));
  x += fmt::format(
      "   <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n    {}\n   </Attribute>\n",
      item("particles/velocity", "Float", 8, n, 3));
  x += fmt::format(
      "   <Attribute Name=\"fragment\" AttributeType=\"Scalar\" Center=\"Node\">\n    {}\n   </Attribute>\n",
      item("particles/fragment", "Int", 8, n, 1));
  x += "  </Grid>\n";
  if (m > 0) {
    x += "  <Grid Name=\"beams\" GridType=\"Uniform\">\n";
    x += fmt::format("   <Topology TopologyType=\"Polyline\" NumberOfElements=\"{}\" NodesPerElement=\"2\">\n    {}\n"
                     "   </Topology>\n",
                     m, item("beams/connectivity", "Int", 4, m, 2));
    x += fmt::format("   <Geometry GeometryType=\"XYZ\">\n    {}\n   </Geometry>\n",
                     item("particles/position", "Float", 8, n, 3));
    x += fmt::format(
        "   <Attribute Name=\"state\" AttributeType=\"Scalar\" Center=\"Cell\">\n    {}\n   </Attribute>\n",
        item("beams/state", "UChar", 1, m, 1));
    x += fmt::format(
        "   <Attribute Name=\"heal_count\" AttributeType=\"Scalar\" Center=\"Cell\">\n    {}\n   </Attribute>\n",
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
