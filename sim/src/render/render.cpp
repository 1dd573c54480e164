#include "fragkit/sim/render/render.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fragkit/error.hpp"
#include "fragkit/sim/render/damage.hpp"
#include "render_font.hpp"

namespace fragkit::sim {

namespace {

constexpr Rgb kInk{30, 30, 30};
constexpr Rgb kWallColour{214, 214, 214};
constexpr Rgb kWallEdge{90, 90, 90};
constexpr Rgb kLabelColour{110, 110, 110};

void set(Image& img, int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  const std::size_t k = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + x);
  img.rgb[k] = c[0], img.rgb[k + 1] = c[1], img.rgb[k + 2] = c[2];
}

void fill(Image& img, int x0, int y0, int x1, int y1, Rgb c) {  // [x0, x1) x [y0, y1)
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) set(img, x, y, c);
}

Image blank(int w, int h) {
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.resize(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (std::size_t k = 0; k < img.rgb.size(); k += 3)
    img.rgb[k] = kBackgroundColour[0], img.rgb[k + 1] = kBackgroundColour[1],
    img.rgb[k + 2] = kBackgroundColour[2];
  return img;
}

// Text with its top-left corner at (x, y), each font pixel a scale x scale block.
void draw_text(Image& img, int x, int y, int scale, const std::string& text, Rgb c) {
  for (std::size_t k = 0; k < text.size(); ++k) {
    const auto& g = detail::glyph(text[k]);
    const int gx = x + static_cast<int>(k) * detail::kGlyphAdvance * scale;
    for (int r = 0; r < detail::kGlyphHeight; ++r)
      for (int col = 0; col < detail::kGlyphWidth; ++col)
        if (g[r] & (1u << (detail::kGlyphWidth - 1 - col)))
          fill(img, gx + col * scale, y + r * scale, gx + (col + 1) * scale, y + (r + 1) * scale,
               c);
  }
}

int text_width(const std::string& text, int scale) {
  return static_cast<int>(text.size()) * detail::kGlyphAdvance * scale;
}

// World position in the view's (right, up, towards the viewer) coordinates.
struct ViewPoint {
  double u, v, w;
};
ViewPoint to_view(View view, double x, double y, double z) {
  // side: looking along +y, so the viewer sits at -y; top: looking along -z from above.
  return view == View::side ? ViewPoint{x, z, -y} : ViewPoint{x, y, z};
}

// HSV to RGB (h, s, v in [0, 1]), the usual six-sector formula (Foley & van Dam, 13.3.4).
Rgb hsv(double h, double s, double v) {
  const double h6 = 6.0 * (h - std::floor(h));
  const int sector = static_cast<int>(h6) % 6;
  const double f = h6 - std::floor(h6);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 0:
      r = v, g = t, b = p;
      break;
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    default:
      r = v, g = p, b = q;
      break;
  }
  auto byte = [](double c) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(c, 0.0, 1.0)));
  };
  return {byte(r), byte(g), byte(b)};
}

void check_camera(const Camera& cam) {
  if (cam.width <= 0 || cam.height <= 0)
    throw Error::parameter("Camera", "width x height",
                           fmt::format("{} x {}", cam.width, cam.height), "both > 0 pixels");
  if (!(cam.pixels_per_metre > 0) || !std::isfinite(cam.pixels_per_metre))
    throw Error::parameter("Camera", "pixels_per_metre", cam.pixels_per_metre,
                           "finite and > 0 [px/m]");
  if (!std::isfinite(cam.left) || !std::isfinite(cam.top))
    throw Error::parameter("Camera", "left, top", fmt::format("{}, {}", cam.left, cam.top),
                           "finite [m]");
}

// Spheres into the cam.width x cam.height rectangle of `img` whose top-left pixel is (ox, oy);
// with `show`, only the particles i with show[i] != 0.
void draw_spheres(Image& img, int ox, int oy, const Camera& cam, const FinalState& s,
                  const std::vector<Rgb>& colour, const std::vector<std::uint8_t>* show = nullptr) {
  const int pw = cam.width, ph = cam.height;
  const double ppm = cam.pixels_per_metre;
  std::vector<double> depth(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph),
                            -std::numeric_limits<double>::infinity());
  // light from the viewer's upper left, unit vector in (right, up, towards viewer)
  const double ln = std::sqrt(0.45 * 0.45 + 0.55 * 0.55 + 0.70 * 0.70);
  const double lu = -0.45 / ln, lv = 0.55 / ln, lw = 0.70 / ln;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (show && !(*show)[i]) continue;
    const ViewPoint c = to_view(cam.view, s.x[i], s.y[i], s.z[i]);
    const double pu = (c.u - cam.left) * ppm, pv = (cam.top - c.v) * ppm;  // centre [px], y down
    const double pr = s.radius[i] * ppm;
    const int x0 = std::max(0, static_cast<int>(std::floor(pu - pr))),
              x1 = std::min(pw - 1, static_cast<int>(std::ceil(pu + pr)));
    const int y0 = std::max(0, static_cast<int>(std::floor(pv - pr))),
              y1 = std::min(ph - 1, static_cast<int>(std::ceil(pv + pr)));
    if (pu + pr < 0 || pv + pr < 0 || pu - pr > pw || pv - pr > ph) continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double du = x + 0.5 - pu, dv = pv - (y + 0.5);  // dv: up
        const double d2 = du * du + dv * dv;
        if (d2 >= pr * pr) continue;
        const double dw = std::sqrt(pr * pr - d2);
        const double z = c.w * ppm + dw;  // the sphere's front surface, towards the viewer [px]
        double& zb = depth[static_cast<std::size_t>(y) * pw + x];
        if (z <= zb) continue;
        zb = z;
        // Lambert's cosine law plus ambient light
        const double cosine = std::max(0.0, (du * lu + dv * lv + dw * lw) / pr);
        const double shade = 0.35 + 0.65 * cosine;
        const Rgb& base = colour[i];
        set(img, ox + x, oy + y,
            {static_cast<std::uint8_t>(std::lround(base[0] * shade)),
             static_cast<std::uint8_t>(std::lround(base[1] * shade)),
             static_cast<std::uint8_t>(std::lround(base[2] * shade))});
      }
  }
}

}  // namespace

Rgb Image::pixel(int x, int y) const {
  const std::size_t k = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x);
  return {rgb.at(k), rgb.at(k + 1), rgb.at(k + 2)};
}

std::vector<Rgb> fragment_colours(const std::vector<std::int64_t>& fragment) {
  std::int64_t max_id = -1;
  for (std::size_t i = 0; i < fragment.size(); ++i) {
    if (fragment[i] < 0)
      throw Error::data("render", fmt::format("particle {} has fragment id {}; ids must be >= 0", i,
                                              fragment[i]));
    max_id = std::max(max_id, fragment[i]);
  }
  std::vector<std::int64_t> count(static_cast<std::size_t>(max_id + 1), 0);
  for (const std::int64_t f : fragment) ++count[static_cast<std::size_t>(f)];
  std::vector<Rgb> out(fragment.size());
  for (std::size_t i = 0; i < fragment.size(); ++i) {
    const std::int64_t f = fragment[i];
    if (f == 0)
      out[i] = kLargestFragmentColour;
    else if (count[static_cast<std::size_t>(f)] == 1)
      out[i] = kDebrisColour;
    else {
      // golden-ratio hue steps: consecutive ids land far apart on the colour wheel
      const double h = 0.02 + 0.6180339887498949 * static_cast<double>(f);
      out[i] = hsv(h, (f / 5) % 2 ? 0.55 : 0.75, (f / 3) % 2 ? 0.80 : 0.95);
    }
  }
  return out;
}

void check_render_input(const FinalState& s) {
  const std::size_t n = s.x.size();
  if (n == 0)
    throw Error::data("render",
                      "no particles to draw (the run kept no final state? output.final_state)");
  auto same = [&](std::size_t got, const char* col) {
    if (got != n)
      throw Error::data("render", fmt::format("column {} has {} entries, x has {}", col, got, n));
  };
  same(s.y.size(), "y");
  same(s.z.size(), "z");
  same(s.radius.size(), "radius");
  same(s.fragment.size(), "fragment");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.z[i]))
      throw Error::data(
          "render", fmt::format("particle {} has a non-finite position ({}, {}, {}) m", i, s.x[i],
                                s.y[i], s.z[i]));
    if (!(s.radius[i] > 0) || !std::isfinite(s.radius[i]))
      throw Error::data(
          "render",
          fmt::format("particle {} has radius {} m; expected finite and > 0", i, s.radius[i]));
  }
}

Image render_spheres(const FinalState& s, const std::vector<Rgb>& colour, const Camera& cam) {
  check_render_input(s);
  if (colour.size() != s.x.size())
    throw Error::data("render",
                      fmt::format("{} colours for {} particles", colour.size(), s.x.size()));
  check_camera(cam);
  Image img = blank(cam.width, cam.height);
  draw_spheres(img, 0, 0, cam, s, colour);
  return img;
}

PictureViews picture_views_from_string(const std::string& s) {
  if (s == "side") return PictureViews::side;
  if (s == "top") return PictureViews::top;
  if (s == "both") return PictureViews::both;
  if (s == "cut") return PictureViews::cut;
  if (s == "side+cut") return PictureViews::side_cut;
  throw Error::parameter("fragsim picture", "--view", s, "side, top, both, cut or side+cut");
}

PictureColour picture_colour_from_string(const std::string& s) {
  if (s == "fragment") return PictureColour::fragment;
  if (s == "damage") return PictureColour::damage;
  throw Error::parameter("fragsim picture", "--colour", s, "fragment or damage");
}

double scale_bar_length(double max_length) {
  if (!(max_length > 0) || !std::isfinite(max_length)) return 0.0;
  const double mm = max_length * 1e3;
  const double decade = std::pow(10.0, std::floor(std::log10(mm)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * decade <= mm * (1 + 1e-12)) return m * decade * 1e-3;
  return decade * 1e-3;
}

namespace {

// Mass-weighted quantile q of `value` (the first value, in ascending order, at which the
// cumulative mass reaches q of the total).
double weighted_quantile(std::vector<std::pair<double, double>> value_mass, double q) {
  std::sort(value_mass.begin(), value_mass.end());
  double total = 0.0;
  for (const auto& vm : value_mass) total += vm.second;
  double cum = 0.0;
  for (const auto& [v, m] : value_mass) {
    cum += m;
    if (cum >= q * total) return v;
  }
  return value_mass.back().first;
}

}  // namespace

PictureFrame picture_frame(const FinalState& s, View view, double fraction) {
  check_render_input(s);
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw Error::parameter("PictureParams", "frame_mass_fraction", fraction, "in (0, 1]");
  constexpr double kMax = std::numeric_limits<double>::max();
  PictureFrame all{kMax, -kMax, kMax, -kMax}, largest = all;
  std::vector<std::pair<double, double>> ulo, uhi, vlo, vhi;
  const bool masses = s.mass.size() == s.x.size();
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const ViewPoint c = to_view(view, s.x[i], s.y[i], s.z[i]);
    const double r = s.radius[i];
    all.u0 = std::min(all.u0, c.u - r), all.u1 = std::max(all.u1, c.u + r);
    all.v0 = std::min(all.v0, c.v - r), all.v1 = std::max(all.v1, c.v + r);
    if (s.fragment[i] == 0) {
      largest.u0 = std::min(largest.u0, c.u - r), largest.u1 = std::max(largest.u1, c.u + r);
      largest.v0 = std::min(largest.v0, c.v - r), largest.v1 = std::max(largest.v1, c.v + r);
    }
    const double m = masses ? s.mass[i] : r * r * r;  // without masses: one density
    ulo.emplace_back(c.u - r, m), uhi.emplace_back(c.u + r, m);
    vlo.emplace_back(c.v - r, m), vhi.emplace_back(c.v + r, m);
  }
  PictureFrame f = all;
  if (fraction < 1.0) {
    const double q = 0.5 * (1.0 - fraction);
    f.u0 = std::min(weighted_quantile(std::move(ulo), q), largest.u0);
    f.u1 = std::max(weighted_quantile(std::move(uhi), 1.0 - q), largest.u1);
    f.v0 = std::min(weighted_quantile(std::move(vlo), q), largest.v0);
    f.v1 = std::max(weighted_quantile(std::move(vhi), 1.0 - q), largest.v1);
  }
  if (view == View::side) f.v0 = std::min(f.v0, 0.0);  // the wall stays in the frame
  return f;
}

namespace {

// One panel of a picture: a view of all particles, or the side view of the cut's slab.
struct Panel {
  View view;
  bool cut;
};

// The damage colour bar, right-aligned at x1 with its top at y: "broken beams 0 % [ramp] 100 %".
void draw_colour_bar(Image& img, int x1, int y, int ts, int bar_w) {
  const int h = detail::kGlyphHeight * ts;
  const std::string lo = "broken beams 0%", hi = "100%";
  const int gap = detail::kGlyphAdvance * ts;
  const int x_hi = x1 - text_width(hi, ts);
  const int x_bar = x_hi - gap - bar_w;
  draw_text(img, x_bar - gap - text_width(lo, ts), y, ts, lo, kInk);
  for (int k = 0; k < bar_w; ++k)
    fill(img, x_bar + k, y, x_bar + k + 1, y + h,
         damage_colour(static_cast<double>(k) / std::max(1, bar_w - 1)));
  draw_text(img, x_hi, y, ts, hi, kInk);
}

}  // namespace

namespace {

// The panels of a picture, left to right.
std::vector<Panel> panels_of(PictureViews views) {
  std::vector<Panel> panels;
  if (views == PictureViews::side || views == PictureViews::both || views == PictureViews::side_cut)
    panels.push_back({View::side, false});
  if (views == PictureViews::top || views == PictureViews::both)
    panels.push_back({View::top, false});
  if (views == PictureViews::cut || views == PictureViews::side_cut)
    panels.push_back({View::side, true});
  return panels;
}

// Particles whose centre lies outside every drawn panel (the side panel's wall band excluded; a
// cut panel draws only its slab).
std::int64_t count_outside(const FinalState& s, const std::vector<Panel>& panels,
                           const std::vector<Camera>& cams,
                           const std::vector<std::uint8_t>& in_slab) {
  std::int64_t out_count = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    bool out = false;
    for (std::size_t k = 0; k < cams.size(); ++k) {
      if (panels[k].cut && !in_slab[i]) continue;
      const Camera& cam = cams[k];
      const double ppm = cam.pixels_per_metre;
      const ViewPoint c = to_view(cam.view, s.x[i], s.y[i], s.z[i]);
      const double bottom = cam.top - cam.height / ppm;
      out = out || c.u < cam.left || c.u > cam.left + cam.width / ppm || c.v > cam.top ||
            c.v < bottom;
    }
    out_count += out;
  }
  return out_count;
}

// The scale bar with its label (and the damage colour bar), then the caption, in the strip
// below the panels (sizes in pixels; ppm: pixels per metre).
void draw_legend(Image& img, int width, int panel_w, int panel_h, int margin, int ts, int line,
                 double ppm, bool damage, const std::string& caption) {
  const double bar_m = scale_bar_length(0.25 * panel_w / ppm);
  const int bar_px = std::max(1, static_cast<int>(std::lround(bar_m * ppm)));
  const int y_bar = panel_h + margin / 2;
  const int thick = std::max(2, 2 * ts);
  const int mid = y_bar + detail::kGlyphHeight * ts / 2;
  fill(img, margin, mid - thick / 2, margin + bar_px, mid - thick / 2 + thick, kInk);
  fill(img, margin, mid - 2 * thick, margin + std::max(1, ts), mid + 2 * thick, kInk);
  fill(img, margin + bar_px - std::max(1, ts), mid - 2 * thick, margin + bar_px, mid + 2 * thick,
       kInk);
  draw_text(img, margin + bar_px + 3 * ts * detail::kGlyphAdvance / 2, y_bar, ts,
            fmt::format("{:g} mm", bar_m * 1e3), kInk);
  if (damage) draw_colour_bar(img, width - margin, y_bar, ts, std::max(16, width / 6));
  if (!caption.empty()) {
    int cs = ts;  // shrink the caption's text until it fits
    while (cs > 1 && text_width(caption, cs) > width - 2 * margin) --cs;
    std::string cap = caption;
    const std::size_t fit =
        static_cast<std::size_t>(std::max(0, (width - 2 * margin) / (detail::kGlyphAdvance * cs)));
    if (cap.size() > fit) cap = cap.substr(0, fit);
    draw_text(img, margin, y_bar + line, cs, cap, kInk);
  }
}

}  // namespace

Image render_picture(const FinalState& s, const PictureParams& p, std::int64_t* outside) {
  if (p.width < 64 || p.width > 20000)
    throw Error::parameter("PictureParams", "width", std::to_string(p.width),
                           "an image width in [64, 20000] px");
  if (!(p.slab >= 0) || !std::isfinite(p.slab))
    throw Error::parameter("PictureParams", "slab", p.slab, "finite and >= 0 [m]");
  check_render_input(s);
  const bool damage = p.colour == PictureColour::damage;
  const std::vector<Rgb> colour =
      damage ? damage_colours(broken_beam_share(s, p.initial_beams)) : fragment_colours(s.fragment);

  const std::vector<Panel> panels = panels_of(p.views);
  std::vector<std::uint8_t> in_slab;
  double slab = p.slab;
  for (const Panel& pn : panels)
    if (pn.cut) {
      if (slab == 0) slab = default_cut_slab(s);
      in_slab = cut_slab_mask(s, cut_plane_y(s), slab);
    }
  const int panel_w = p.width / static_cast<int>(panels.size());
  const int margin = std::max(4, panel_w / 25);
  const int wall_px = std::max(3, panel_w / 60);  // wall band under z = 0 in the side view

  struct Extent {
    double u0, u1, v0, v1;
  };
  std::vector<Extent> ext;
  for (const Panel& pn : panels) {  // a cut is framed as the side view: the panels align
    const PictureFrame f = picture_frame(s, pn.view, p.frame_mass_fraction);
    ext.push_back({f.u0, f.u1, f.v0, f.v1});
  }
  // one scale for all panels; a panel is at most as high as it is wide
  double ppm = std::numeric_limits<double>::max();
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const int extra = panels[k].view == View::side ? wall_px : 0;
    ppm = std::min(ppm, (panel_w - 2.0 * margin) / (ext[k].u1 - ext[k].u0));
    ppm = std::min(ppm, (panel_w - 2.0 * margin - extra) / (ext[k].v1 - ext[k].v0));
  }
  int panel_h = 0;
  for (std::size_t k = 0; k < panels.size(); ++k)
    panel_h = std::max(panel_h, static_cast<int>(std::ceil((ext[k].v1 - ext[k].v0) * ppm)) +
                                    2 * margin + (panels[k].view == View::side ? wall_px : 0));

  std::vector<Camera> cams;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    Camera cam;
    cam.view = panels[k].view;
    cam.pixels_per_metre = ppm;
    cam.width = panel_w;
    cam.height = panel_h;
    cam.left = 0.5 * (ext[k].u0 + ext[k].u1) - 0.5 * panel_w / ppm;
    cam.top = cam.view == View::side ? ext[k].v1 + margin / ppm
                                     : 0.5 * (ext[k].v0 + ext[k].v1) + 0.5 * panel_h / ppm;
    cams.push_back(cam);
  }
  const std::int64_t out_count = count_outside(s, panels, cams, in_slab);
  if (outside) *outside = out_count;
  std::string caption = p.caption;
  if (out_count > 0)
    caption += fmt::format("{}{} particle{} outside the frame", caption.empty() ? "" : "   ",
                           out_count, out_count == 1 ? "" : "s");

  const int ts = std::clamp(p.width / 400, 1, 5);  // text scale
  const int line = (detail::kGlyphHeight + 4) * ts;
  const int strip = margin / 2 + line * (caption.empty() ? 1 : 2) + margin / 2;
  Image img = blank(p.width, panel_h + strip);

  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Camera& cam = cams[k];
    const int ox = static_cast<int>(k) * panel_w;
    if (cam.view == View::side) {
      const int wall_row = static_cast<int>(std::lround(cam.top * ppm));  // pixel row of z = 0
      fill(img, ox, wall_row, ox + panel_w, std::min(panel_h, wall_row + wall_px), kWallColour);
      fill(img, ox, wall_row, ox + panel_w, wall_row + std::max(1, wall_px / 4), kWallEdge);
    }
    draw_spheres(img, ox, 0, cam, s, colour, panels[k].cut ? &in_slab : nullptr);
    if (panels.size() > 1 || panels[k].cut) {
      const std::string label =
          panels[k].cut ? fmt::format("cut, slab {:.3g} mm", slab * 1e3)
                        : (cam.view == View::side ? std::string("side") : std::string("top"));
      draw_text(img, ox + margin / 2, margin / 2, ts, label, kLabelColour);
      if (k > 0) fill(img, ox, 0, ox + 1, panel_h, kLabelColour);
    }
  }

  draw_legend(img, p.width, panel_w, panel_h, margin, ts, line, ppm, damage, caption);
  return img;
}

}  // namespace fragkit::sim
