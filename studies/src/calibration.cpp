// Virtual uniaxial test of a bonded block (calibration.hpp): block builder, the loading
// loop with rigid grips and local damping, the fits, the report and the CSV.
#include "fragkit/studies/calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/delaunay_bonds.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/packer.hpp"
#include "fragkit/sim/sample_density.hpp"

namespace fragkit::sim {

namespace {

constexpr const char* kOwner = "CalibrationParams";

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Least-squares line y = a + b x: slope b and its standard error (0 with < 3 points).
struct LineFit {
  double slope = 0, slope_se = 0;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  LineFit f;
  if (n < 2) return f;
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < n; ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  if (!(sxx > 0)) return f;
  f.slope = sxy / sxx;
  if (n > 2) {
    double ss = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double r = y[k] - my - f.slope * (x[k] - mx);
      ss += r * r;
    }
    f.slope_se = std::sqrt(ss / static_cast<double>(n - 2) / sxx);
  }
  return f;
}

// Slope of displacement u against initial coordinate c over the particles in `set`.
double displacement_slope(const std::vector<std::int32_t>& set, const std::vector<double>& c0,
                          const std::vector<double>& c) {
  double m0 = 0, mu = 0;
  for (auto i : set) {
    m0 += c0[i];
    mu += c[i] - c0[i];
  }
  const double n = static_cast<double>(set.size());
  m0 /= n;
  mu /= n;
  double sxx = 0, sxy = 0;
  for (auto i : set) {
    sxx += (c0[i] - m0) * (c0[i] - m0);
    sxy += (c0[i] - m0) * (c[i] - c0[i] - mu);
  }
  return sxx > 0 ? sxy / sxx : 0.0;
}

// Fraction of the segment a -> b inside the box [lo, hi] (Liang-Barsky clipping).
double fraction_inside(const V3& a, const V3& b, const V3& lo, const V3& hi) {
  double t0 = 0, t1 = 1;
  const double p0[3] = {a.x, a.y, a.z}, d[3] = {b.x - a.x, b.y - a.y, b.z - a.z};
  const double l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (p0[k] < l[k] || p0[k] > h[k]) return 0;
      continue;
    }
    double ta = (l[k] - p0[k]) / d[k], tb = (h[k] - p0[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t1 <= t0) return 0;
  }
  return t1 - t0;
}

void require(bool ok, const char* field, const char* option, double value,
             const std::string& rule) {
  if (!ok) throw Error::parameter(kOwner, fmt::format("{} ({})", field, option), value, rule);
}

}  // namespace

std::string to_string(LoadingMode m) {
  return m == LoadingMode::tension ? "tension" : "compression";
}

LoadingMode loading_mode_from_string(const std::string& s, const std::string& option) {
  if (s == "tension") return LoadingMode::tension;
  if (s == "compression") return LoadingMode::compression;
  throw Error::parameter(kOwner, fmt::format("mode ({})", option), s, "tension or compression");
}

void CalibrationParams::validate() const {
  require(strain_rate >= 0 && std::isfinite(strain_rate), "strain_rate", "--strain-rate",
          strain_rate, "strain_rate >= 0 [1/s] (0 = automatic)");
  require(max_strain > 0 && max_strain <= 0.5, "max_strain", "--max-strain", max_strain,
          "0 < max_strain <= 0.5");
  require(failure_drop > 0 && failure_drop < 1, "failure_drop", "--failure-drop", failure_drop,
          "0 < failure_drop < 1");
  require(width_diameters >= 3 && width_diameters <= 100, "width_diameters", "--width",
          width_diameters, "3 <= width_diameters <= 100 [mean diameters]");
  require(aspect_ratio >= 1 && aspect_ratio <= 10, "aspect_ratio", "--aspect", aspect_ratio,
          "1 <= aspect_ratio <= 10");
  require(grip_diameters >= 0.5 && grip_diameters <= 0.25 * aspect_ratio * width_diameters,
          "grip_diameters", "--grip", grip_diameters,
          "0.5 <= grip_diameters <= height / 4 [mean diameters]");
  require(local_damping >= 0 && local_damping < 1, "local_damping", "--damping", local_damping,
          "0 <= local_damping < 1");
  require(ramp_transit_times >= 0 && std::isfinite(ramp_transit_times), "ramp_transit_times",
          "--ramp", ramp_transit_times, "ramp_transit_times >= 0");
  require(fit_fraction > 0 && fit_fraction <= 1, "fit_fraction", "--fit-fraction", fit_fraction,
          "0 < fit_fraction <= 1");
  require(records >= 10 && records <= 1000000, "records", "--records", records,
          "10 <= records <= 1000000");
  require(particle_diameter >= 0 && std::isfinite(particle_diameter), "particle_diameter",
          "--diameter", particle_diameter, "particle_diameter >= 0 [m] (0 = the scene's)");
}

double scene_mean_diameter(const Scene& scene) {
  const Packing p = load_sample(scene.sample, nullptr, scene.integration.threads);
  double sum = 0;
  for (double r : p.radius) sum += r;
  return 2.0 * sum / static_cast<double>(p.size());
}

Packing calibration_block(const Scene& scene, const CalibrationParams& params,
                          double mean_diameter) {
  params.validate();
  if (!scene.sample.packing_file.empty())
    throw Error::parameter(
        "Scene", "sample.packing_file", scene.sample.packing_file,
        "empty for calibration (the block is made by fragkit's packer with the scene's "
        "size_spread, seed and bonding rule)");
  if (!(mean_diameter > 0 && std::isfinite(mean_diameter)))
    throw Error::parameter(kOwner, "particle_diameter (--diameter)", mean_diameter,
                           "particle_diameter > 0 [m]");
  const SampleParams& sp = scene.sample;
  // Box in packer units (mean diameter about 1): the block's width plus a margin of two
  // diameters each side; copies of the periodic box are stacked along z for the height.
  const double w = params.width_diameters, h = params.aspect_ratio * params.width_diameters,
               margin = 2.0;
  const double side = w + 2 * margin;
  const int copies = static_cast<int>(std::ceil((h + 2 * margin) / side));
  // <d^3> = 1 + s^2
  const double v_particle = std::numbers::pi / 6 * (1 + sp.size_spread * sp.size_spread);
  const auto n_box = static_cast<std::size_t>(std::ceil(0.62 * side * side * side / v_particle));
  BoxPackerOptions opt;
  opt.threads = scene.integration.threads;
  opt.start_fraction = sp.packer_start_fraction;
  const BoxPacking box =
      pack_periodic_box_densest(n_box, sp.size_spread, sp.seed, opt,
                                BoxPackerOptions{}.start_fraction, "sample.packer_start_fraction");
  const double L = box.box_side;

  std::vector<Vec3> pos;
  std::vector<double> rad;
  pos.reserve(n_box * copies);
  rad.reserve(n_box * copies);
  for (int c = 0; c < copies; ++c)
    for (std::size_t i = 0; i < box.position.size(); ++i) {
      pos.push_back({box.position[i][0], box.position[i][1], box.position[i][2] + c * L});
      rad.push_back(box.radius[i]);
    }
  const double cx = L / 2, cy = L / 2, cz = copies * L / 2;
  // The box was scaled by < 1 % to remove overlaps: carve in units of its mean diameter.
  double dsum = 0;
  for (double r : box.radius) dsum += 2 * r;
  const double d_box = dsum / static_cast<double>(box.radius.size());
  const double hw = 0.5 * w * d_box, hh = 0.5 * h * d_box;
  std::vector<std::int32_t> keep(pos.size(), -1);
  std::int32_t next = 0;
  double ksum = 0;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const double r = rad[i];
    if (std::abs(pos[i][0] - cx) + r <= hw && std::abs(pos[i][1] - cy) + r <= hw &&
        std::abs(pos[i][2] - cz) + r <= hh) {
      keep[i] = next++;
      ksum += 2 * r;
    }
  }
  if (next < 8) throw Error::data("calibration", "the block holds fewer than 8 particles");
  Packing p;
  p.bonds = delaunay_bonds(pos, rad, bond_criterion(sp), keep);
  const double scale = mean_diameter / (ksum / next);  // [m per packer unit]
  p.position.resize(next);
  p.radius.resize(next);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (keep[i] < 0) continue;
    // centred on the z axis, bottom face one block height above the wall z = 0
    p.position[keep[i]] = {(pos[i][0] - cx) * scale, (pos[i][1] - cy) * scale,
                           (pos[i][2] - cz + 3 * hh) * scale};
    p.radius[keep[i]] = rad[i] * scale;
  }
  p.seed = sp.seed;
  p.origin = fmt::format(
      "calibration block {} x {} x {} mean diameters, size_spread {}, seed {}, bond_length_factor "
      "{}",
      w, w, h, sp.size_spread, sp.seed, sp.bond_length_factor);
  if (sp.bonding == BondingRule::touching)  // the delaunay text is kept as it was
    p.origin = fmt::format(
        "calibration block {} x {} x {} mean diameters, size_spread {}, seed {}, bonding touching, "
        "touching_gap {}",
        w, w, h, sp.size_spread, sp.seed, sp.touching_gap);
  return p;
}

namespace {

// Bounding box of the particles [m].
struct Box {
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY, zlo = INFINITY,
         zhi = -INFINITY;
};

// Mean diameter, area, height, solid fraction and counts of the sample into res; its box.
Box measure_sample(const Packing& sample, CalibrationResult& res) {
  const std::size_t n = sample.size();
  double dsum = 0, zlo = INFINITY, zhi = -INFINITY, xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY,
         yhi = -INFINITY, vol = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = sample.radius[i];
    const auto& x = sample.position[i];
    dsum += 2 * r;
    xlo = std::min(xlo, x[0] - r), xhi = std::max(xhi, x[0] + r);
    ylo = std::min(ylo, x[1] - r), yhi = std::max(yhi, x[1] + r);
    zlo = std::min(zlo, x[2] - r), zhi = std::max(zhi, x[2] + r);
    vol += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  res.mean_diameter = dsum / static_cast<double>(n);
  res.area = (xhi - xlo) * (yhi - ylo);
  res.height = zhi - zlo;
  res.solid_fraction = vol / (res.area * res.height);
  res.particles = n;
  res.beams = sample.bonds.size();
  if (zlo <= 0) throw Error::data("calibration", "the sample must lie above the wall z = 0");
  return {xlo, xhi, ylo, yhi, zlo, zhi};
}

// The grips and the gauge between them.
struct Grips {
  std::vector<std::int32_t> top, bottom, free_idx;
  double zb = -INFINITY, zt = INFINITY;  // innermost grip centres [m]
};

// Grips: particles whose centre is within g [m] of the bottom or top face.
Grips find_grips(const Packing& sample, const Box& box, double g) {
  Grips gr;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const double z = sample.position[i][2];
    const auto id = static_cast<std::int32_t>(i);
    if (z < box.zlo + g) {
      gr.bottom.push_back(id);
      gr.zb = std::max(gr.zb, z);
    } else if (z > box.zhi - g) {
      gr.top.push_back(id);
      gr.zt = std::min(gr.zt, z);
    } else {
      gr.free_idx.push_back(id);
    }
  }
  if (gr.top.empty() || gr.bottom.empty() || gr.free_idx.empty() || !(gr.zt > gr.zb))
    throw Error::data(
        "calibration",
        fmt::format("the sample has {} bottom-grip, {} top-grip and {} free particles; "
                    "expected all three non-empty (lower --grip or enlarge the sample)",
                    gr.bottom.size(), gr.top.size(), gr.free_idx.size()));
  return gr;
}

// Reference coordinates [m] and the free particles of the middle half and middle third of
// the gauge (local axial and lateral strains).
struct Gauge {
  std::vector<double> x0, y0, z0;
  std::vector<std::int32_t> mid_half, mid_third;
};
Gauge gauge_of(const Packing& sample, const std::vector<std::int32_t>& free_idx, double zb,
               double L0) {
  const std::size_t n = sample.size();
  Gauge gg;
  std::vector<double>&x0 = gg.x0, &y0 = gg.y0, &z0 = gg.z0;
  x0.resize(n), y0.resize(n), z0.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    x0[i] = sample.position[i][0];
    y0[i] = sample.position[i][1];
    z0[i] = sample.position[i][2];
  }
  for (auto i : free_idx) {
    if (z0[i] >= zb + 0.25 * L0 && z0[i] <= zb + 0.75 * L0) gg.mid_half.push_back(i);
    if (std::abs(z0[i] - (zb + 0.5 * L0)) <= L0 / 6) gg.mid_third.push_back(i);
  }
  if (gg.mid_half.size() < 2 || gg.mid_third.size() < 2)
    throw Error::data("calibration",
                      "too few particles in the middle of the gauge to measure local strains");
  return gg;
}

// Rigid grips: the integrator leaves their v and w as prescribed.
void make_rigid(const Grips& gr, ParticleState& s) {
  for (auto idx : {&gr.top, &gr.bottom})
    for (auto i : *idx) {
      s.inv_mass[i] = 0.0;
      s.inv_inertia[i] = 0.0;
      s.w[i] = V3{};
    }
}

// Interior volume for the Love-Weber stress: one mean diameter in from the lateral faces, the
// middle third of the gauge along z (reference coordinates).
struct Core {
  V3 lo, hi;
  double volume = 0;  // [m^3]
};
Core interior_core(const Box& box, double mean_diameter, double zb, double L0) {
  const double hx = 0.5 * (box.xhi - box.xlo), hy = 0.5 * (box.yhi - box.ylo),
               xm = 0.5 * (box.xhi + box.xlo), ym = 0.5 * (box.yhi + box.ylo);
  const double cx = hx - mean_diameter > 0.25 * hx ? hx - mean_diameter : 0.5 * hx;
  const double cy = hy - mean_diameter > 0.25 * hy ? hy - mean_diameter : 0.5 * hy;
  const V3 core_lo{xm - cx, ym - cy, zb + L0 / 3}, core_hi{xm + cx, ym + cy, zb + 2 * L0 / 3};
  const double core_volume =
      (core_hi.x - core_lo.x) * (core_hi.y - core_lo.y) * (core_hi.z - core_lo.z);
  return {core_lo, core_hi, core_volume};
}

// Nominal axial stress of the interior volume (Love-Weber average, e.g. Christoffersen,
// Mehrabadi & Nemat-Nasser, J. Appl. Mech. 48, 339, 1981): sigma_zz = -(1/V0) sum_c
// w_c f_j,z (x0_j - x0_i)_z over beams and Hertz contacts of bonded pairs, w_c = fraction
// of the reference branch inside V0; reference branches make it force per initial area,
// like the grip stress. (Contacts of never-bonded pairs are not counted.)
class InteriorStress {
 public:
  InteriorStress(const Engine& e, const Core& core, const std::vector<double>& x0,
                 const std::vector<double>& y0, const std::vector<double>& z0)
      : e_(e), core_(core), x0_(x0), y0_(y0), z0_(z0) {}

  double operator()() {
    const BeamSet& beams = e_.beams();
    const ParticleState& s = e_.state();
    const ContactLaw& law = e_.contact_law();
    // (filled on first use; beams that healing of never-bonded pairs appends are added then)
    for (std::size_t k = core_weight_.size(); k < beams.size(); ++k) {
      const std::int32_t i = beams.i[k], j = beams.j[k];
      core_weight_.push_back(fraction_inside(V3{x0_[i], y0_[i], z0_[i]}, V3{x0_[j], y0_[j], z0_[j]},
                                             core_.lo, core_.hi));
    }
    double sum = 0;
    for (std::size_t k = 0; k < beams.size(); ++k) {
      if (core_weight_[k] == 0) continue;
      const std::int32_t i = beams.i[k], j = beams.j[k];
      double fz = 0;
      if (beams.intact[k]) fz += beam_loads<false>(beams, k, s).f_j.z;
      const V3 r = s.x[j] - s.x[i];
      const double dist = norm(r), xi = s.radius[i] + s.radius[j] - dist;
      if (xi > 0) {
        const double r_eff = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
        fz += hertz_force(law.e_star_pair, r_eff, xi) * r.z / dist;  // pushes j away from i
      }
      sum += core_weight_[k] * fz * (z0_[j] - z0_[i]);
    }
    return -sum / core_.volume;
  }

 private:
  const Engine& e_;
  Core core_;
  const std::vector<double>&x0_, &y0_, &z0_;
  std::vector<double> core_weight_;  // per engine beam: fraction of its reference branch inside
};

// Cundall local damping: dv_c = -alpha dt |F_c| / m sign(v_c), per component
void local_damping(const std::vector<std::int32_t>& free_idx, double alpha, double dt,
                   ParticleState& s) {
  for (auto i : free_idx) {
    const double cf = alpha * dt * s.inv_mass[i], cm = alpha * dt * s.inv_inertia[i];
    const V3 f = s.f[i], m = s.m[i];
    V3& v = s.v[i];
    V3& w = s.w[i];
    v.x -= std::copysign(cf * std::abs(f.x), v.x);
    v.y -= std::copysign(cf * std::abs(f.y), v.y);
    v.z -= std::copysign(cf * std::abs(f.z), v.z);
    w.x -= std::copysign(cm * std::abs(m.x), w.x);
    w.y -= std::copysign(cm * std::abs(m.y), w.y);
    w.z -= std::copysign(cm * std::abs(m.z), w.z);
  }
}

// Kinetic energy of the free particles relative to the affine axial field the grips impose
// (that part is the steady deformation itself, not a dynamic error) [J].
double kinetic_off_affine(const ParticleState& s, const std::vector<std::int32_t>& free_idx,
                          const std::vector<double>& z0, double vz, double zb, double L0) {
  const double rate = 2.0 * vz / L0, z_mid = zb + 0.5 * L0;
  double ke = 0;
  for (auto i : free_idx) {
    const V3 dv{s.v[i].x, s.v[i].y, s.v[i].z - rate * (z0[i] - z_mid)};
    ke += 0.5 * (s.mass[i] * norm2(dv) + s.inertia[i] * norm2(s.w[i]));
  }
  return ke;
}

// Strength, kinetic ratios and the E and nu fits over the records up to fit_fraction of the
// strain at peak (after the ramp).
void fit_curve(const CalibrationParams& params, double peak_strain, double peak_time, double t_ramp,
               CalibrationResult& res) {
  for (const auto& pt : res.curve)
    res.strength_interior = std::max(res.strength_interior, std::abs(pt.stress_interior));
  res.strain_at_peak = peak_strain;
  res.fit_max_strain = params.fit_fraction * std::abs(peak_strain);
  std::vector<double> eg, el, sg, lat, si;
  double ke_peak_dist = INFINITY;
  for (const auto& pt : res.curve) {
    if (std::abs(pt.time - peak_time) < ke_peak_dist) {
      ke_peak_dist = std::abs(pt.time - peak_time);
      res.kinetic_ratio_at_peak = pt.elastic > 0 ? pt.kinetic / pt.elastic : 0.0;
    }
    if (std::abs(pt.strain) > res.fit_max_strain || pt.time <= t_ramp)
      continue;  // steady loading only
    eg.push_back(pt.strain);
    el.push_back(pt.strain_local);
    sg.push_back(pt.stress);
    si.push_back(pt.stress_interior);
    lat.push_back(pt.strain_lateral);
    if (pt.elastic > 0)
      res.kinetic_ratio_max = std::max(res.kinetic_ratio_max, pt.kinetic / pt.elastic);
  }
  res.fit_points = static_cast<int>(eg.size());
  if (res.fit_points < 3)
    throw Error::data(
        "calibration",
        fmt::format("only {} records after the ramp and up to {:.3g} x the strain at "
                    "peak ({:.4g}); raise --records or --fit-fraction, or lower --ramp",
                    res.fit_points, params.fit_fraction, peak_strain));
  const LineFit fi = fit_line(el, si), fl = fit_line(el, sg), fg = fit_line(eg, sg),
                fn = fit_line(el, lat);
  res.youngs_modulus = fi.slope;
  res.youngs_modulus_se = fi.slope_se;
  res.youngs_modulus_boundary = fl.slope;
  res.youngs_modulus_boundary_se = fl.slope_se;
  res.youngs_modulus_grip = fg.slope;
  res.youngs_modulus_grip_se = fg.slope_se;
  res.poisson_ratio = -fn.slope;
  res.poisson_ratio_se = fn.slope_se;
}

// The scene the block is loaded in: the sphere's particle density, Verlet, no progress.
Scene calibration_scene(const Scene& scene_in) {
  Scene scene = scene_in;
  // bulk: the particles get the density they have in the scene's sphere, not in the block
  if (scene.sample.density_kind == DensityKind::bulk) {
    scene.sample.density = particle_density(
        scene.sample, load_sample(scene.sample, nullptr, scene.integration.threads));
    scene.sample.density_kind = DensityKind::particle;
  }
  scene.integration.integrator = Integrator::velocity_verlet;  // grips need Verlet (see header)
  scene.output.progress = false;
  return scene;
}

}  // namespace

CalibrationResult calibrate_sample(const Scene& scene_in, const Packing& sample,
                                   const CalibrationParams& params) {
  params.validate();
  sample.check("calibration sample");
  const Scene scene = calibration_scene(scene_in);

  CalibrationResult res;
  res.mode = params.mode;
  const std::size_t n = sample.size();
  const Box box = measure_sample(sample, res);
  const Grips gr = find_grips(sample, box, params.grip_diameters * res.mean_diameter);
  const std::vector<std::int32_t>&top = gr.top, &bottom = gr.bottom, &free_idx = gr.free_idx;
  const double zb = gr.zb;
  res.grip_particles = top.size() + bottom.size();
  res.gauge_length = gr.zt - zb;
  const double L0 = res.gauge_length;
  const Gauge gauge = gauge_of(sample, free_idx, zb, L0);
  const std::vector<double>&x0 = gauge.x0, &y0 = gauge.y0, &z0 = gauge.z0;
  std::vector<double> xc(n), yc(n), zc(n);

  Engine e(scene, sample);
  const double dt = e.time_step();
  res.time_step = dt;
  ParticleState& s = e.mutable_state();
  make_rigid(gr, s);

  res.beam_modulus = scene.beam.youngs_modulus;
  res.wave_speed = std::sqrt(scene.beam.youngs_modulus / scene.sample.density);
  const double transit = L0 / res.wave_speed;
  res.strain_rate =
      params.strain_rate > 0
          ? params.strain_rate
          : std::min(scene.breaking.threshold_strain, params.max_strain) / (50.0 * transit);
  const double sign = params.mode == LoadingMode::tension ? 1.0 : -1.0;
  const double t_ramp = params.ramp_transit_times * transit;
  res.ramp_time = t_ramp;
  const double v_grip = 0.5 * res.strain_rate * L0;  // each grip [m/s]
  // time to max_strain: the linear ramp covers strain_rate t_ramp / 2
  const double t_end = params.max_strain / res.strain_rate + 0.5 * t_ramp;
  const auto steps_planned = static_cast<std::int64_t>(std::ceil(t_end / dt));
  const std::int64_t record_every = std::max<std::int64_t>(1, steps_planned / params.records);
  const std::int64_t step_limit = 2 * steps_planned + 10;

  const double inv_area = 1.0 / res.area;
  auto grip_stress = [&](double& top_s, double& bot_s) {
    double ft = 0, fb = 0;
    for (auto i : top) ft -= s.f[i].z;  // the sample pulls the top grip down in tension
    for (auto i : bottom) fb += s.f[i].z;
    top_s = ft * inv_area;
    bot_s = fb * inv_area;
  };
  InteriorStress interior_stress(e, interior_core(box, res.mean_diameter, zb, L0), x0, y0, z0);
  const std::int32_t ref_top = top.front(), ref_bottom = bottom.front();
  auto grip_strain = [&] {
    return ((s.x[ref_top].z - z0[ref_top]) - (s.x[ref_bottom].z - z0[ref_bottom])) / L0;
  };

  double peak = 0, peak_strain = 0, peak_time = 0, peak_top = 0, peak_bottom = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const double alpha = params.local_damping;
  bool failed = false;
  while (e.step_count() < step_limit) {
    // grip velocities at mid-step: the drift x += dt v integrates the ramp exactly
    const double ramp = t_ramp > 0 ? std::min(1.0, (e.time() + 0.5 * dt) / t_ramp) : 1.0;
    const double vz = sign * v_grip * ramp;
    for (auto i : top) s.v[i] = V3{0, 0, vz};
    for (auto i : bottom) s.v[i] = V3{0, 0, -vz};
    e.step();
    if (alpha > 0) local_damping(free_idx, alpha, dt, s);
    double st, sb;
    grip_stress(st, sb);
    const double stress = 0.5 * (st + sb);
    const double strain = grip_strain();
    if (std::abs(stress) > peak) {
      peak = std::abs(stress);
      peak_strain = strain;
      peak_time = e.time();
      peak_top = st;
      peak_bottom = sb;
    }
    const bool last = std::abs(strain) >= params.max_strain;
    if (e.step_count() % record_every == 0 || last) {
      CalibrationPoint pt;
      pt.time = e.time();
      pt.strain = strain;
      for (std::size_t i = 0; i < n; ++i) {
        xc[i] = s.x[i].x;
        yc[i] = s.x[i].y;
        zc[i] = s.x[i].z;
      }
      pt.strain_local = displacement_slope(gauge.mid_half, z0, zc);
      pt.strain_lateral = 0.5 * (displacement_slope(gauge.mid_third, x0, xc) +
                                 displacement_slope(gauge.mid_third, y0, yc));
      pt.stress = stress;
      pt.stress_interior = interior_stress();
      pt.stress_top = st;
      pt.stress_bottom = sb;
      pt.broken = e.broken();
      pt.kinetic = kinetic_off_affine(s, free_idx, z0, vz, zb, L0);
      const Energies en = e.energies();
      pt.elastic = en.beam_elastic + en.contact_elastic;
      res.curve.push_back(pt);
      if (e.broken() > 0 && std::abs(stress) < params.failure_drop * peak &&
          std::abs(strain) > std::abs(peak_strain)) {
        failed = true;
        break;
      }
    }
    if (last) break;
  }
  res.wall_seconds = seconds_since(t0);
  res.steps = e.step_count();
  res.failed = failed;
  res.strength = peak;
  res.grip_imbalance_at_peak = peak > 0 ? std::abs(peak_top - peak_bottom) / peak : 0.0;
  fit_curve(params, peak_strain, peak_time, t_ramp, res);
  return res;
}

CalibrationResult calibrate(const Scene& scene, const CalibrationParams& params) {
  params.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const double d =
      params.particle_diameter > 0 ? params.particle_diameter : scene_mean_diameter(scene);
  const Packing block = calibration_block(scene, params, d);
  const double build = seconds_since(t0);
  CalibrationResult r = calibrate_sample(scene, block, params);
  r.build_seconds = build;
  return r;
}

std::string calibration_report(const CalibrationResult& r, const std::string& scene_name) {
  std::string o;
  o += fmt::format("# Calibration: uniaxial {} of scene '{}'\n\n", to_string(r.mode), scene_name);
  o += "| quantity | value |\n|---|---|\n";
  o += fmt::format(
      "| Young's modulus E (interior stress / local strain) | {:.4g} Pa ± {:.2g} (slope s.e.) |\n",
      r.youngs_modulus, r.youngs_modulus_se);
  o += fmt::format("| E (grip force / bounding area, local strain) | {:.4g} Pa ± {:.2g} |\n",
                   r.youngs_modulus_boundary, r.youngs_modulus_boundary_se);
  o += fmt::format("| E (grip force / bounding area, grip strain) | {:.4g} Pa ± {:.2g} |\n",
                   r.youngs_modulus_grip, r.youngs_modulus_grip_se);
  o += fmt::format("| E / E_b (beam.youngs_modulus) | {:.4f} |\n",
                   r.youngs_modulus / r.beam_modulus);
  o += fmt::format("| Poisson ratio nu | {:.4f} ± {:.2g} |\n", r.poisson_ratio, r.poisson_ratio_se);
  o +=
      fmt::format("| strength (peak \\|grip stress\\|, bounding area) | {:.4g} Pa |\n", r.strength);
  o += fmt::format("| strength (peak \\|interior stress\\|, records) | {:.4g} Pa |\n",
                   r.strength_interior);
  o += fmt::format("| strain at peak (grip) | {:.5g} |\n", r.strain_at_peak);
  o += fmt::format("| failed (stress fell after the peak) | {} |\n", r.failed ? "yes" : "no");
  o +=
      fmt::format("| fit | {} records, \\|strain\\| <= {:.4g} |\n", r.fit_points, r.fit_max_strain);
  o += fmt::format(
      "| quasi-static: kinetic / elastic energy | {:.3g} at peak, max {:.3g} in the fit range |\n",
      r.kinetic_ratio_at_peak, r.kinetic_ratio_max);
  o += fmt::format("| grip force imbalance at peak | {:.3g} |\n", r.grip_imbalance_at_peak);
  o += fmt::format("| strain rate | {:.4g} 1/s (transit time L/c = {:.3g} s, c = {:.4g} m/s) |\n",
                   r.strain_rate, r.gauge_length / r.wave_speed, r.wave_speed);
  o += fmt::format("| sample | {} particles ({} in grips), {} beams, mean diameter {:.4g} m |\n",
                   r.particles, r.grip_particles, r.beams, r.mean_diameter);
  o += fmt::format(
      "| geometry | area {:.4g} m^2, height {:.4g} m, gauge {:.4g} m, solid fraction {:.4f} |\n",
      r.area, r.height, r.gauge_length, r.solid_fraction);
  o += fmt::format(
      "| cost | {} steps of {:.4g} s, {:.2f} s wall (+ {:.2f} s building the block) |\n", r.steps,
      r.time_step, r.wall_seconds, r.build_seconds);
  return o;
}

void write_calibration_csv(const CalibrationResult& r, const std::string& path) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    if (!f) throw Error::output("calibration", path, "cannot open for writing");
    f << "strain,stress_Pa,strain_lateral,broken_beams,strain_local,stress_interior_Pa,stress_top_"
         "Pa,stress_bottom_Pa,"
         "time_s,kinetic_J,elastic_J\n";
    for (const auto& p : r.curve)
      f << fmt::format("{:.9g},{:.9g},{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                       p.strain, p.stress, p.strain_lateral, p.broken, p.strain_local,
                       p.stress_interior, p.stress_top, p.stress_bottom, p.time, p.kinetic,
                       p.elastic);
    f.flush();
    if (!f) throw Error::output("calibration", path, "write failed");
  }
  out.commit();
}

}  // namespace fragkit::sim
