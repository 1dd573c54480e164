#include "fragkit/studies/resting.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fragkit/error.hpp"

namespace fragkit::studies {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

std::array<double, 3> centre_of_mass(const Fragment3D& f) {
  double m = 0;
  std::array<double, 3> c{0, 0, 0};
  for (std::size_t i = 0; i < f.centre.size(); ++i) {
    const double w = f.mass.empty() ? 1.0 : f.mass[i];
    m += w;
    for (int k = 0; k < 3; ++k) c[k] += w * f.centre[i][k];
  }
  for (auto& v : c) v /= m;
  return c;
}

// Two unit vectors completing n to a right-handed frame (e1, e2, n).
void frame(const std::array<double, 3>& n, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d nn(n[0], n[1], n[2]);
  const Eigen::Vector3d t =
      std::abs(nn.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  e1 = (t - t.dot(nn) * nn).normalized();
  e2 = nn.cross(e1);
}

}  // namespace

const char* to_string(RestKind k) {
  switch (k) {
    case RestKind::single:
      return "single";
    case RestKind::collinear:
      return "collinear";
    case RestKind::planar:
      return "planar";
    case RestKind::hull_face:
      return "hull_face";
  }
  return "?";
}

RestingPose resting_pose(const Fragment3D& f) {
  const std::size_t n = f.centre.size();
  if (n == 0 || f.radius.size() != n || (!f.mass.empty() && f.mass.size() != n))
    throw Error::data("resting pose", fmt::format("fragment of {} centres, {} radii, {} masses", n,
                                                  f.radius.size(), f.mass.size()));
  RestingPose pose;
  if (n == 1) return pose;
  const auto c = centre_of_mass(f);
  const Eigen::Vector3d com(c[0], c[1], c[2]);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double size2 = 0;
  for (const auto& p : f.centre) {
    const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - com;
    cov += d * d.transpose();
    size2 = std::max(size2, d.squaredNorm());
  }
  cov /= double(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);  // eigenvalues ascending
  const Eigen::Vector3d ev = es.eigenvalues();
  // spread across the line / plane below 1e-6 of the fragment's size (the eigen solver's
  // rounding is ~1e-16 of the largest eigenvalue)
  const double tol2 = 1e-12 * std::max(ev(2), std::numeric_limits<double>::min());
  (void)size2;
  if (n == 2 || ev(1) <= tol2) {  // collinear: the axis lies on the glass; any normal across it
    const Eigen::Vector3d axis = es.eigenvectors().col(2);
    Eigen::Vector3d e1, e2;
    frame({axis.x(), axis.y(), axis.z()}, e1, e2);
    pose.normal = {e1.x(), e1.y(), e1.z()};
    pose.kind = RestKind::collinear;
    return pose;
  }
  if (n == 3 || ev(0) <= tol2) {  // planar: the plane lies on the glass
    const Eigen::Vector3d nn = es.eigenvectors().col(0);
    pose.normal = {nn.x(), nn.y(), nn.z()};
    pose.kind = RestKind::planar;
    return pose;
  }
  std::vector<Point> pts;
  pts.reserve(n);
  for (const auto& p : f.centre) pts.emplace_back(p[0], p[1], p[2]);
  Mesh hull;
  CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  for (const auto face : hull.faces()) {
    Eigen::Vector3d v[3];
    int k = 0;
    for (const auto vx : CGAL::vertices_around_face(hull.halfedge(face), hull)) {
      if (k == 3) break;
      const Point& q = hull.point(vx);
      v[k++] = Eigen::Vector3d(q.x(), q.y(), q.z());
    }
    if (k < 3) continue;
    Eigen::Vector3d nn = (v[1] - v[0]).cross(v[2] - v[0]);
    const double len = nn.norm();
    if (!(len > 0)) continue;
    nn /= len;  // outward (CGAL orients hull faces counter-clockwise seen from outside)
    const double h = nn.dot(v[0] - com);  // distance of the centre of mass below the face's plane
    if (h < best) best = h, best_n = nn;
  }
  if (!std::isfinite(best))
    throw Error::numerical("resting pose",
                           fmt::format("no hull face found for a fragment of {} particles", n));
  // the glass touches that face: its normal into the fragment is minus the outward normal
  pose.normal = {-best_n.x(), -best_n.y(), -best_n.z()};
  pose.com_height = best;
  pose.kind = RestKind::hull_face;
  return pose;
}

std::vector<Disc> project(const Fragment3D& f, const RestingPose& pose, double angle) {
  Eigen::Vector3d e1, e2;
  frame(pose.normal, e1, e2);
  const double ca = std::cos(angle), sa = std::sin(angle);
  const Eigen::Vector3d a = ca * e1 + sa * e2, b = -sa * e1 + ca * e2;
  const auto c = centre_of_mass(f);
  const Eigen::Vector3d com(c[0], c[1], c[2]);
  std::vector<Disc> d;
  d.reserve(f.centre.size());
  for (std::size_t i = 0; i < f.centre.size(); ++i) {
    const Eigen::Vector3d p = Eigen::Vector3d(f.centre[i][0], f.centre[i][1], f.centre[i][2]) - com;
    d.push_back({p.dot(a), p.dot(b), f.radius[i]});
  }
  const std::size_t particles = d.size();
  for (const auto& bond : f.bonds) {
    const auto i = static_cast<std::size_t>(bond[0]), j = static_cast<std::size_t>(bond[1]);
    if (i >= particles || j >= particles || i == j) continue;
    const double rb = 0.5 * std::min(f.radius[i], f.radius[j]);
    const Eigen::Vector3d pi(f.centre[i][0], f.centre[i][1], f.centre[i][2]);
    const Eigen::Vector3d pj(f.centre[j][0], f.centre[j][1], f.centre[j][2]);
    const double len = (pj - pi).norm();
    // a rod disc at distance s from i lies inside particle i for s <= r_i - rb, inside j for
    // s >= len - (r_j - rb)
    const double s0 = f.radius[i] - rb, s1 = len - (f.radius[j] - rb);
    if (!(len > 0) || s1 <= s0) continue;
    const int steps = static_cast<int>(std::ceil((s1 - s0) / (0.5 * rb)));
    for (int k = 0; k <= steps; ++k) {
      const double s = s0 + (s1 - s0) * k / steps;
      const Eigen::Vector3d q = pi + (pj - pi) * (s / len) - com;
      d.push_back({q.dot(a), q.dot(b), rb});
    }
  }
  return d;
}

}  // namespace fragkit::studies
