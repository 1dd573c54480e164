// Pictures of a run's final state, rendered by fragkit itself (paper Fig. 1b and the insets
// of Fig. 4): orthographic views of the particles as spheres of their true radius with a
// per-pixel depth buffer and Lambert + ambient shading, one colour per fragment, a scale bar
// in mm and a caption line. No graphics library: the image is an RGB raster (png_writer.hpp
// writes it).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim {

using Rgb = std::array<std::uint8_t, 3>;

/// An 8-bit RGB raster, rows top to bottom.
struct Image {
  int width = 0;                  ///< [px]
  int height = 0;                 ///< [px]
  std::vector<std::uint8_t> rgb;  ///< width x height x 3 bytes, pixel (x, y) at 3 (y width + x)
  Rgb pixel(int x, int y) const;  ///< colour of pixel (x, y); x right, y down
};

/// Background (white) of every picture.
inline constexpr Rgb kBackgroundColour{255, 255, 255};
/// Colour of the largest fragment (fragment id 0): a neutral grey.
inline constexpr Rgb kLargestFragmentColour{175, 175, 175};
/// Colour of single-particle fragments (debris): dark grey.
inline constexpr Rgb kDebrisColour{70, 70, 70};

/// Direction of view. side: looking along +y (horizontal), image right = +x, image up = +z, so
/// the wall z = 0 is at the bottom and the impact direction (-z) points down. top: looking down
/// along -z from above, image right = +x, image up = +y.
enum class View { side, top };

/// An orthographic camera: view, scale and the world coordinates of the image's top-left corner.
/// Pixel (i, j) covers the world square [left + i/s, left + (i+1)/s) x (top - (j+1)/s, top - j/s]
/// (s = pixels_per_metre) in the view's (right, up) coordinates; it shows a sphere when its
/// centre falls inside the sphere's projected disc.
struct Camera {
  View view = View::side;
  double pixels_per_metre = 1e5;  ///< scale [px/m]
  double left = 0.0;              ///< world coordinate along image right at the left edge [m] (x)
  double top = 0.0;  ///< world coordinate along image up at the top edge [m] (z side, y top)
  int width = 0;     ///< [px], > 0
  int height = 0;    ///< [px], > 0
};

/// Per-particle colours from fragment ids (ids numbered by decreasing mass, as
/// label_fragments): id 0 kLargestFragmentColour, fragments of one particle kDebrisColour,
/// every other fragment its own hue (golden-ratio steps around the colour wheel, so ids close
/// in rank, i.e. in mass, get clearly different colours; with hundreds of fragments two far
/// apart in rank may look alike). Throws fragkit::Error (data) for a negative id.
std::vector<Rgb> fragment_colours(const std::vector<std::int64_t>& fragment);

/// Refuses what cannot be drawn, throwing fragkit::Error (data) naming the column or particle:
/// no particles, x/y/z/radius/fragment of different lengths, a non-finite position, a
/// radius that is not finite and > 0.
void check_render_input(const FinalState& state);

/// The particles of `state` (x, y, z, radius [m]) as spheres seen through `cam`, coloured by
/// `colour` (one per particle), on kBackgroundColour. Depth buffer per pixel (the sphere
/// nearest the viewer wins); shade = colour x (0.35 + 0.65 max(0, n.l)), n the sphere's
/// surface normal at the pixel, l the light from the viewer's upper left (Lambert's cosine
/// law with an ambient term). Throws fragkit::Error (data) for bad input (check_render_input,
/// colour count) and (parameter) for a camera without pixels or a scale that is not > 0.
Image render_spheres(const FinalState& state, const std::vector<Rgb>& colour, const Camera& cam);

/// Which panels render_picture draws: side, top, both (side and top), cut (the side view of
/// the slab |y - y_c| < slab / 2 about the sphere's centre plane, see damage.hpp), side_cut
/// (side and cut).
enum class PictureViews { side, top, both, cut, side_cut };
/// "side", "top", "both", "cut" or "side+cut"; throws fragkit::Error (parameter) naming
/// `--view` otherwise.
PictureViews picture_views_from_string(const std::string& s);

/// How render_picture colours the particles: by fragment (fragment_colours) or by the share
/// of their initial beams that broke (damage_colours, with a colour bar).
enum class PictureColour { fragment, damage };
/// "fragment" or "damage"; throws fragkit::Error (parameter) naming `--colour` otherwise.
PictureColour picture_colour_from_string(const std::string& s);

/// What render_picture draws.
struct PictureParams {
  int width = 1200;  ///< image width [px], in [64, 20000] (both: two panels side by side)
  PictureViews views = PictureViews::side;
  std::string caption;  ///< caption line under the picture (empty: none)
  /// Framing: each panel shows the box holding this central fraction of the mass along each of
  /// its two axes (mass-weighted quantiles (1 - f)/2 and (1 + f)/2 of the particles' near and far
  /// edges), widened to hold all of the largest fragment (id 0), so far-flying debris does not
  /// shrink the sample; 1 frames every particle. In (0, 1] [1].
  double frame_mass_fraction = 0.98;
  PictureColour colour = PictureColour::fragment;
  /// damage: the first initial_beams beams of the state are the sample's bonds (-1: all)
  std::int64_t initial_beams = -1;
  /// cut panels: slab thickness [m] about y_c = cut_plane_y(state); 0 = default_cut_slab
  /// (2 mean particle diameters); >= 0
  double slab = 0.0;
};

/// A panel's frame: world extent along the view's image right (u) and up (v) axes [m].
struct PictureFrame {
  double u0 = 0, u1 = 0;  ///< [m]
  double v0 = 0, v1 = 0;  ///< [m]
};

/// The frame render_picture fits into a panel of `view` (PictureParams::frame_mass_fraction;
/// the side view's frame always reaches down to the wall z = 0). Throws fragkit::Error (data)
/// as check_render_input, (parameter) for a fraction outside (0, 1].
PictureFrame picture_frame(const FinalState& state, View view, double frame_mass_fraction);

/// The picture of a final state: the panels (side view with the wall drawn at z = 0, top
/// view, cut: the side view of the slab's particles only, framed as the side view), each
/// centred on its picture_frame at one common scale (each panel at most as high as it is
/// wide), a scale bar of 1, 2 or 5 x 10^k mm with its label, with damage colours a colour bar
/// of the broken share (0 to 100 %), and the caption below. Particles whose centre falls
/// outside a drawn panel (a cut panel: of those in its slab) are counted: the caption then
/// ends in "   K particles outside the frame" and `*outside` (when not null) receives K (0
/// when all are in). Throws fragkit::Error as render_spheres and broken_beam_share and
/// (parameter) for a width outside [64, 20000], a frame_mass_fraction outside (0, 1] or a
/// slab that is not finite and >= 0.
Image render_picture(const FinalState& state, const PictureParams& params,
                     std::int64_t* outside = nullptr);

/// The scale bar length render_picture picks: the largest 1, 2 or 5 x 10^k mm not above
/// `max_length` [m]. Returns [m].
double scale_bar_length(double max_length);

}  // namespace fragkit::sim
