#include "fragkit/sim/morphology.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/scene_file.hpp"

namespace fragkit::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void check_len(std::size_t got, std::size_t want, const char* column) {
  if (got != want)
    throw Error::data("morphology", fmt::format("final state column {} has {} entries, expected {}",
                                                column, got, want));
}

void check_input(const FinalState& f, const Packing& p) {
  const std::size_t n = f.x.size();
  if (n == 0)
    throw Error::data("morphology",
                      "the final state has no particles (output.final_state = false?)");
  for (const auto& [col, name] :
       {std::pair{&f.y, "y"}, {&f.z, "z"}, {&f.radius, "radius"}, {&f.mass, "mass"}})
    check_len(col->size(), n, name);
  check_len(f.fragment.size(), n, "fragment");
  if (p.size() != n)
    throw Error::data(
        "morphology",
        fmt::format("the initial sample has {} particles, the final state {}", p.size(), n));
  check_len(p.radius.size(), n, "initial radius");
  const std::size_t m = f.beam_i.size();
  check_len(f.beam_j.size(), m, "beam_j");
  check_len(f.beam_intact.size(), m, "beam_intact");
  if (!f.beam_heal_count.empty()) check_len(f.beam_heal_count.size(), m, "beam_heal_count");
  if (m < p.bonds.size())
    throw Error::data("morphology",
                      fmt::format("the final state has {} beams, fewer than the sample's {} bonds",
                                  m, p.bonds.size()));
  for (std::size_t b = 0; b < m; ++b) {
    if (f.beam_i[b] < 0 || f.beam_j[b] < 0 || static_cast<std::size_t>(f.beam_i[b]) >= n ||
        static_cast<std::size_t>(f.beam_j[b]) >= n)
      throw Error::data("morphology",
                        fmt::format("beam {} joins particles {} and {}, but there are {} particles",
                                    b, f.beam_i[b], f.beam_j[b], n));
    if (b < p.bonds.size() && (p.bonds[b].i != f.beam_i[b] || p.bonds[b].j != f.beam_j[b]))
      throw Error::data(
          "morphology",
          fmt::format("beam {} joins particles {} and {}, but the sample's bond {} joins {} "
                      "and {} (final state and sample of different runs?)",
                      b, f.beam_i[b], f.beam_j[b], b, p.bonds[b].i, p.bonds[b].j));
  }
}

// Particles within one mean diameter d of the lowest point among `members`; centroid axis and
// radius as in the file comment of morphology.hpp.
struct Zone {
  std::int64_t count = 0;
  double radius = 0.0;
};
Zone contact_zone(const std::vector<std::size_t>& members, const double* x, const double* y,
                  const double* z, const std::vector<double>& r, const std::vector<double>& w,
                  double d) {
  double low = std::numeric_limits<double>::max();
  for (const std::size_t i : members) low = std::min(low, z[i] - r[i]);
  double cx = 0, cy = 0, wsum = 0;
  std::vector<std::size_t> zone;
  for (const std::size_t i : members)
    if (z[i] - r[i] < low + d) {
      zone.push_back(i);
      cx += w[i] * x[i], cy += w[i] * y[i], wsum += w[i];
    }
  cx /= wsum, cy /= wsum;
  Zone out;
  out.count = static_cast<std::int64_t>(zone.size());
  for (const std::size_t i : zone)
    out.radius = std::max(out.radius, std::hypot(x[i] - cx, y[i] - cy) + r[i]);
  return out;
}

std::uint64_t pair_key(std::int64_t i, std::int64_t j) {
  if (i > j) std::swap(i, j);
  return (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint64_t>(j);
}

// Body frame of the largest fragment: the rotation R that best maps its initial onto its final
// positions (Kabsch, Acta Cryst. A 32, 922 (1976): SVD of the mass-weighted covariance), so a
// fragment tumbling after the rebound is measured along its own impact axis R e_z.
struct BodyFrame {
  Eigen::Matrix3d R;  // p - c = R (p0 - c0)
  Eigen::Vector3d c;  // final centre of mass [m]
};
BodyFrame body_frame(const FinalState& f, const std::vector<std::size_t>& largest,
                     const std::vector<double>& x0, const std::vector<double>& y0,
                     const std::vector<double>& z0, double m_max) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), c0 = Eigen::Vector3d::Zero();
  for (const std::size_t i : largest) {
    c += f.mass[i] * Eigen::Vector3d(f.x[i], f.y[i], f.z[i]);
    c0 += f.mass[i] * Eigen::Vector3d(x0[i], y0[i], z0[i]);
  }
  c /= m_max, c0 /= m_max;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (const std::size_t i : largest)
    H += f.mass[i] * (Eigen::Vector3d(x0[i], y0[i], z0[i]) - c0) *
         (Eigen::Vector3d(f.x[i], f.y[i], f.z[i]) - c).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  // no reflection
  fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixV() * fix * svd.matrixU().transpose();  // p - c = R (p0 - c0)
  return {R, c};
}

// Largest extent of the fragment's particles over `directions` horizontal directions in its
// body frame (bx, by) [m].
double lateral_extent(const std::vector<std::size_t>& largest, const std::vector<double>& bx,
                      const std::vector<double>& by, const std::vector<double>& radius,
                      int directions) {
  double extent = 0.0;
  for (int k = 0; k < directions; ++k) {
    const double th = std::numbers::pi * k / directions, ux = std::cos(th), uy = std::sin(th);
    double a = std::numeric_limits<double>::max(), b = -a;
    for (const std::size_t i : largest) {
      const double s = bx[i] * ux + by[i] * uy;
      a = std::min(a, s - radius[i]), b = std::max(b, s + radius[i]);
    }
    extent = std::max(extent, b - a);
  }
  return extent;
}

// The kind of the last break of each pair in the bond log (none: no log).
std::unordered_map<std::uint64_t, std::int8_t> last_breaks(const BondLog* log) {
  std::unordered_map<std::uint64_t, std::int8_t> last_break;
  if (log)
    for (std::size_t e = 0; e < log->size(); ++e)
      if (log->kind[e] != static_cast<std::int8_t>(BondEventKind::healed))
        last_break[pair_key(log->i[e], log->j[e])] = log->kind[e];
  return last_break;
}

}  // namespace

void MorphologyParams::validate() const {
  if (!(meridional_angle_deg > 0 && meridional_angle_deg < 90))
    throw Error::parameter("MorphologyParams", "meridional_angle_deg", meridional_angle_deg,
                           "in (0, 90) degrees");
  if (lateral_directions < 1)
    throw Error::parameter("MorphologyParams", "lateral_directions",
                           static_cast<double>(lateral_directions), ">= 1");
}

Morphology measure_morphology(const FinalState& f, const Packing& p, const BondLog* log,
                              const MorphologyParams& par) {
  par.validate();
  check_input(f, p);
  const std::size_t n = f.x.size();
  Morphology m;
  m.particles = static_cast<std::int64_t>(n);

  std::vector<double> x0(n), y0(n), z0(n);
  double rsum = 0, zlo0 = std::numeric_limits<double>::max(), zhi0 = -zlo0;
  for (std::size_t i = 0; i < n; ++i) {
    x0[i] = p.position[i][0], y0[i] = p.position[i][1], z0[i] = p.position[i][2];
    rsum += p.radius[i];
    zlo0 = std::min(zlo0, z0[i] - p.radius[i]);
    zhi0 = std::max(zhi0, z0[i] + p.radius[i]);
  }
  m.initial_diameter = zhi0 - zlo0;
  const double D = m.initial_diameter, d = 2.0 * rsum / static_cast<double>(n);
  m.mean_particle_diameter = d;

  // the largest fragment (id 0: label_fragments numbers fragments by decreasing mass)
  std::vector<std::size_t> largest;
  double mass = 0, m_max = 0, pz = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mass += f.mass[i];
    if (f.fragment[i] != 0) continue;
    largest.push_back(i);
    m_max += f.mass[i];
    pz += f.mass[i] * (f.vz.size() == n ? f.vz[i] : 0.0);
  }
  if (largest.empty())
    throw Error::data("morphology", "no particle belongs to fragment 0 (the largest fragment)");
  m.largest_particles = static_cast<std::int64_t>(largest.size());
  m.largest_mass_fraction = m_max / mass;
  m.velocity_z = pz / m_max;

  const BodyFrame frame = body_frame(f, largest, x0, y0, z0, m_max);
  const Eigen::Matrix3d& R = frame.R;
  const Eigen::Vector3d& c = frame.c;
  m.tilt_deg = std::acos(std::clamp(R(2, 2), -1.0, 1.0)) / kDeg;
  // final positions in the body frame: R^T (p - c) + c, so an untilted fragment keeps its
  // coordinates
  std::vector<double> bx(n), by(n), bz(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d b = R.transpose() * (Eigen::Vector3d(f.x[i], f.y[i], f.z[i]) - c) + c;
    bx[i] = b.x(), by[i] = b.y(), bz[i] = b.z();
  }

  double lo = std::numeric_limits<double>::max(), hi = -lo, lo_world = lo;
  for (const std::size_t i : largest) {
    lo = std::min(lo, bz[i] - f.radius[i]), hi = std::max(hi, bz[i] + f.radius[i]);
    lo_world = std::min(lo_world, f.z[i] - f.radius[i]);
  }
  m.lowest_point = lo_world;
  m.height = hi - lo;
  m.flattening = 1.0 - m.height / D;

  m.lateral_extent = lateral_extent(largest, bx, by, f.radius, par.lateral_directions);
  m.lateral_ratio = m.lateral_extent / D;

  const Zone now = contact_zone(largest, bx.data(), by.data(), bz.data(), f.radius, f.mass, d);
  const Zone before = contact_zone(largest, x0.data(), y0.data(), z0.data(), p.radius, f.mass, d);
  m.contact_particles = now.count;
  m.contact_radius = now.radius;
  m.contact_ratio = now.radius / (0.5 * D);
  m.contact_radius_initial = before.radius;
  m.contact_ratio_initial = before.radius / (0.5 * D);

  // cracks: above the contact zone in the final state, directions in the initial one
  const double floor = lo + d;
  auto above = [&](std::int32_t i) { return bz[i] - f.radius[i] >= floor; };
  double cx = 0, cy = 0, wsum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = p.radius[i] * p.radius[i] * p.radius[i];  // one density: mass ~ r^3
    cx += w * x0[i], cy += w * y0[i], wsum += w;
  }
  cx /= wsum, cy /= wsum;
  const double cos_cut = std::cos(par.meridional_angle_deg * kDeg);
  // 1: meridional, 0: not, -1: midpoint on the axis (no azimuth)
  auto meridional = [&](std::int32_t i, std::int32_t j) {
    const double nx = x0[j] - x0[i], ny = y0[j] - y0[i], nz = z0[j] - z0[i];
    const double mx = 0.5 * (x0[i] + x0[j]) - cx, my = 0.5 * (y0[i] + y0[j]) - cy;
    const double rho = std::hypot(mx, my), len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (rho <= 1e-9 * D || len == 0.0) return -1;
    return std::abs((-my * nx + mx * ny) / (rho * len)) > cos_cut ? 1 : 0;
  };
  const std::unordered_map<std::uint64_t, std::int8_t> last_break = last_breaks(log);
  std::int64_t region_meridional = 0, region_counted = 0;
  for (std::size_t b = 0; b < f.beam_i.size(); ++b) {
    const std::int32_t i = f.beam_i[b], j = f.beam_j[b];
    if (!above(i) || !above(j)) continue;
    const bool initial = b < p.bonds.size();
    const int mer = meridional(i, j);
    if (initial) {
      ++m.region_beams;
      if (mer >= 0) ++region_counted, region_meridional += mer;
    }
    const bool was_beam = initial || (b < f.beam_heal_count.size() && f.beam_heal_count[b] > 0);
    if (f.beam_intact[b] || !was_beam) continue;
    ++m.cracks;
    if (mer > 0) ++m.meridional;
    const auto it = last_break.find(pair_key(i, j));
    if (it == last_break.end())
      ++m.cracks_mode_unknown;
    else if (it->second == static_cast<std::int8_t>(BondEventKind::broken_stretching))
      ++m.cracks_stretching;
    else
      ++m.cracks_bending;
  }
  if (m.cracks > 0) {
    const double q = static_cast<double>(m.meridional) / static_cast<double>(m.cracks);
    m.meridional_share = q;
    m.meridional_share_error = std::sqrt(q * (1 - q) / static_cast<double>(m.cracks));
  }
  if (region_counted > 0)
    m.region_meridional_share = static_cast<double>(region_meridional) / region_counted;
  return m;
}

MorphologyRow read_morphology(const std::filesystem::path& path, const MorphologyParams& params) {
  if (!std::filesystem::is_regular_file(path))
    throw Error::missing_file("morphology", path, "run file");
  if (!is_hdf5_file(path))
    throw Error::bad_file("morphology", path, "not an HDF5 file (expected a fragsim run file)");
  const H5Reader in(path);
  const RunSummary s = read_run_summary(in);
  const FinalState f = read_final_state(in);
  if (!in.has(std::string(kPackingGroup) + "/position"))
    throw Error::bad_file("morphology", path,
                          "dataset /packing/position is missing (the initial sample)");
  const Packing p = read_packing_group(in);
  BondLog log;
  const bool has_log = in.has("bond_log/pairs") && in.has("bond_log/kind");
  if (has_log) {
    const auto pairs = in.read_ints("bond_log/pairs");
    const auto kind = in.read_ints("bond_log/kind");
    if (pairs.size() != 2 * kind.size())
      throw Error::bad_file(
          "morphology", path,
          fmt::format("/bond_log/pairs has {} values for {} events in /bond_log/kind", pairs.size(),
                      kind.size()));
    for (std::size_t e = 0; e < kind.size(); ++e) {
      log.time.push_back(0.0);
      log.step.push_back(0);
      log.i.push_back(static_cast<std::int32_t>(pairs[2 * e]));
      log.j.push_back(static_cast<std::int32_t>(pairs[2 * e + 1]));
      log.x.push_back(0.0), log.y.push_back(0.0), log.z.push_back(0.0);
      log.kind.push_back(static_cast<std::int8_t>(kind[e]));
    }
  }
  MorphologyRow row;
  row.run_file = path.string();
  row.scene = in.attribute_string("/", "scene_name").value_or("?");
  if (in.has("scene"))
    row.impact_velocity = parse_scene(in.read_string("scene"), path.string()).impact.velocity;
  row.fragments =
      f.fragment.empty() ? 0 : *std::max_element(f.fragment.begin(), f.fragment.end()) + 1;
  row.kinetic_kept = std::numeric_limits<double>::quiet_NaN();
  if (in.has("time_series/kinetic_translational") && s.energy_input > 0) {
    const auto kt = in.read_doubles("time_series/kinetic_translational");
    const auto kr = in.read_doubles("time_series/kinetic_rotational");
    if (!kt.empty() && kr.size() == kt.size())
      row.kinetic_kept = (kt.back() + kr.back()) / s.energy_input;
  }
  row.simulated_time = s.simulated_time;
  row.stop_reason = to_string(s.stop_reason);
  row.morphology = measure_morphology(f, p, has_log ? &log : nullptr, params);
  return row;
}

std::string morphology_report(const Morphology& m) {
  std::string out;
  out += fmt::format(
      "morphology    largest fragment ({} particles): flattening 1 - h/D = {:.4f} (h = {:.4g} m, "
      "D = {:.4g} m), lateral extent {:.4f} D\n",
      m.largest_particles, m.flattening, m.height, m.initial_diameter, m.lateral_ratio);
  out += fmt::format(
      "              contact zone (within d = {:.3g} m of its lowest point): {} particles, radius "
      "{:.4f} R0 (initially {:.4f} R0)\n",
      m.mean_particle_diameter, m.contact_particles, m.contact_ratio, m.contact_ratio_initial);
  out += fmt::format(
      "              lowest point {:.4g} m above the wall, v_z {:+.4g} m/s, tilt {:.3g} deg{}\n",
      m.lowest_point, m.velocity_z, m.tilt_deg,
      m.lowest_point < 0 ? " (still pressed on the wall: not the permanent shape)" : "");
  if (m.cracks == 0) {
    out +=
        fmt::format("cracks        none above the contact zone ({} beams there)\n", m.region_beams);
  } else {
    out += fmt::format(
        "cracks        {} broken beams above the contact zone: meridional share {:.3f} +- {:.3f} "
        "(isotropic {:.3f}; all {} beams there {:.3f})\n",
        m.cracks, m.meridional_share, m.meridional_share_error, kIsotropicMeridionalShare,
        m.region_beams, m.region_meridional_share);
    out += fmt::format("              last break by stretching {}, by bending/shear {}{}\n",
                       m.cracks_stretching, m.cracks_bending,
                       m.cracks_mode_unknown
                           ? fmt::format(", unknown {} (no bond log)", m.cracks_mode_unknown)
                           : "");
  }
  return out;
}

std::string morphology_csv_header() {
  return "run_file,scene,impact_velocity_m_s,particles,fragments,largest_mass_fraction,kinetic_"
         "kept,simulated_time_s,"
         "stop_reason,initial_diameter_m,mean_particle_diameter_m,largest_particles,height_m,"
         "flattening,"
         "lateral_extent_m,lateral_ratio,contact_particles,contact_radius_m,contact_ratio,contact_"
         "radius_initial_m,"
         "contact_ratio_initial,lowest_point_m,velocity_z_m_s,tilt_deg,cracks,meridional,"
         "meridional_share,"
         "meridional_share_error,region_beams,region_meridional_share,cracks_stretching,cracks_"
         "bending,"
         "cracks_mode_unknown";
}

std::string morphology_csv_line(const MorphologyRow& r) {
  const Morphology& m = r.morphology;
  auto quote = [](const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  return fmt::format(
      "{},{},{:.17g},{},{},{:.17g},{:.17g},{:.17g},{},{:.17g},{:.17g},{},{:.17g},{:.17g},{:.17g},"
      "{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.17g},{:.17g},{},"
      "{:.17g},{},{},{}",
      quote(r.run_file), quote(r.scene), r.impact_velocity, m.particles, r.fragments,
      m.largest_mass_fraction, r.kinetic_kept, r.simulated_time, r.stop_reason, m.initial_diameter,
      m.mean_particle_diameter, m.largest_particles, m.height, m.flattening, m.lateral_extent,
      m.lateral_ratio, m.contact_particles, m.contact_radius, m.contact_ratio,
      m.contact_radius_initial, m.contact_ratio_initial, m.lowest_point, m.velocity_z, m.tilt_deg,
      m.cracks, m.meridional, m.meridional_share, m.meridional_share_error, m.region_beams,
      m.region_meridional_share, m.cracks_stretching, m.cracks_bending, m.cracks_mode_unknown);
}

void write_morphology_csv(const std::filesystem::path& path,
                          const std::vector<MorphologyRow>& rows) {
  std::string text = morphology_csv_header() + "\n";
  for (const auto& r : rows) text += morphology_csv_line(r) + "\n";
  write_file_atomically(path, text, "morphology");
}

}  // namespace fragkit::sim
