// How a fragment lies on the scanner glass, and what the scanner sees of it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fragkit/studies/disc_union.hpp"

namespace fragkit::studies {

/// One fragment in 3D: its particles (spheres).
struct Fragment3D {
  std::vector<std::array<double, 3>> centre;  ///< particle centres [m]
  std::vector<double> radius;                 ///< particle radii [m]
  std::vector<double> mass;  ///< particle masses [kg] (weights of the centre of mass)
  std::vector<std::array<std::int32_t, 2>> bonds;  ///< intact beams (indices into centre)
};

/// Which way the fragment rests on the glass.
enum class RestKind : std::int8_t {
  single = 0,     ///< one particle: any direction
  collinear = 1,  ///< centres on a line: the line lies flat
  planar = 2,     ///< centres in a plane: the plane lies flat
  hull_face = 3,  ///< the facet of the centres' convex hull nearest the centre of mass
};
const char* to_string(RestKind k);

/// The resting orientation: the glass normal pointing into the fragment.
struct RestingPose {
  std::array<double, 3> normal{0, 0,
                               1};  ///< unit normal of the glass, from the glass into the fragment
  double com_height =
      0;  ///< distance of the centre of mass from the resting face's plane [m] (0 for flat cases)
  RestKind kind = RestKind::single;
};

/// The stable rest of a rigid fragment on a horizontal plane: of the faces of the convex hull
/// of the particle centres, the one whose plane is nearest the centre of mass (the face on
/// which the centre of mass sits lowest; the foot of the perpendicular then lies inside that
/// face, so the rest is stable, and it is the rest of least potential energy). For equal radii
/// this is the convex hull of the spheres themselves (hull of centres grown by r). Centres
/// on a line or in a plane (up to 1e-9 of the fragment's size) lie flat on that line or
/// plane. Hull by CGAL (convex_hull_3, exact predicates).
RestingPose resting_pose(const Fragment3D& f);

/// The fragment seen from the glass side: each particle's disc projected orthographically
/// along the pose's normal, in the plane's own axes rotated by `angle` [rad] about the normal,
/// centred on the projected centre of mass, in metres. Each bond is drawn too, as a rod of
/// radius half the smaller particle's (the cement between the grains: a fragment's shadow is
/// connected as the fragment is, also where a stretched beam holds two particles apart or two
/// spheres touch in a single point): discs of that radius every half radius along the part of
/// the bond outside both particles (the chain of discs departs from a rod by < 1/30 of its radius).
std::vector<Disc> project(const Fragment3D& f, const RestingPose& pose, double angle);
std::vector<Disc> project(const Fragment3D& f, const RestingPose& pose, double angle);

}  // namespace fragkit::studies
