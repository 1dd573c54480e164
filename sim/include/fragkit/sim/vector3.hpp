// Small fixed-size vector, quaternion and 3x3 matrix types for the engine's inner loops
// (inline, no allocation). Units are those of the quantities stored in them.
#pragma once

#include <cmath>

namespace fragkit::sim {

/// A 3-vector (position [m], velocity [m/s], force [N], ...).
struct V3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 operator*(V3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
inline V3& operator+=(V3& a, V3 b) {
  a.x += b.x;
  a.y += b.y;
  a.z += b.z;
  return a;
}
inline V3& operator-=(V3& a, V3 b) {
  a.x -= b.x;
  a.y -= b.y;
  a.z -= b.z;
  return a;
}
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm2(V3 a) { return dot(a, a); }
inline double norm(V3 a) { return std::sqrt(dot(a, a)); }

/// Rotation matrix, row-major; maps body-frame vectors to the world frame.
struct M33 {
  double a[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
};
/// R v (body to world).
inline V3 mul(const M33& r, V3 v) {
  return {r.a[0] * v.x + r.a[1] * v.y + r.a[2] * v.z, r.a[3] * v.x + r.a[4] * v.y + r.a[5] * v.z,
          r.a[6] * v.x + r.a[7] * v.y + r.a[8] * v.z};
}
/// R^T v (world to body).
inline V3 mul_t(const M33& r, V3 v) {
  return {r.a[0] * v.x + r.a[3] * v.y + r.a[6] * v.z, r.a[1] * v.x + r.a[4] * v.y + r.a[7] * v.z,
          r.a[2] * v.x + r.a[5] * v.y + r.a[8] * v.z};
}

/// Unit quaternion w + (x, y, z); orientation body -> world.
struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

/// Hamilton product a b (apply b first, then a).
inline Quat mul(Quat a, Quat b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline Quat normalized(Quat q) {
  const double s = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}
/// |phi|^2 [rad^2] below which quat_from_rotation_vector uses its series.
inline constexpr double kSmallRotation2 = 2.5e-3;
/// cos(a/2) and sin(a/2)/a from a^2 by their Taylor series to a^6, in Horner form with
/// multiplications only; a template so that 4-lane vectors (the drift) run the same lines.
template <class T>
inline void rotation_series(const T& a2, T& c, T& s) {
  c = 1.0 + a2 * (-1.0 / 8.0 + a2 * (1.0 / 384.0 - a2 * (1.0 / 46080.0)));
  s = 0.5 + a2 * (-1.0 / 48.0 + a2 * (1.0 / 3840.0 - a2 * (1.0 / 645120.0)));
}
/// Rotation by the rotation vector phi [rad] (axis phi/|phi|, angle |phi|). Uses a Taylor
/// series for small angles (error < 1e-16 for |phi| < 0.05) to avoid sin/cos in the step.
inline Quat quat_from_rotation_vector(V3 phi) {
  const double a2 = norm2(phi);
  double c, s;  // cos(a/2), sin(a/2)/a
  if (a2 < kSmallRotation2) {
    rotation_series(a2, c, s);
  } else {
    const double a = std::sqrt(a2);
    c = std::cos(0.5 * a);
    s = std::sin(0.5 * a) / a;
  }
  return {c, s * phi.x, s * phi.y, s * phi.z};
}
/// Conjugate: the inverse rotation of a unit quaternion.
inline Quat conj(Quat q) { return {q.w, -q.x, -q.y, -q.z}; }
/// The unit quaternion whose rotation matrix has the columns e0, e1, e0 x e1 (e0, e1
/// orthonormal); Shepperd's method (J. Guidance Control 1, 223, 1978), branch on the
/// largest of w, x, y, z for accuracy.
inline Quat quat_from_frame(V3 e0, V3 e1) {
  const V3 e2 = cross(e0, e1);
  const double m00 = e0.x, m10 = e0.y, m20 = e0.z, m01 = e1.x, m11 = e1.y, m21 = e1.z, m02 = e2.x,
               m12 = e2.y, m22 = e2.z;
  const double tr = m00 + m11 + m22;
  Quat q;
  if (tr > 0.0) {
    const double s = 2.0 * std::sqrt(tr + 1.0);
    q = {0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s};
  } else if (m00 > m11 && m00 > m22) {
    const double s = 2.0 * std::sqrt(1.0 + m00 - m11 - m22);
    q = {(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s};
  } else if (m11 > m22) {
    const double s = 2.0 * std::sqrt(1.0 + m11 - m00 - m22);
    q = {(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m22 - m00 - m11);
    q = {(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s};
  }
  return normalized(q);
}
/// The first two columns of rotation_matrix(q), R e_x and R e_y, for a unit quaternion.
inline void frame_axes(Quat q, V3& ex, V3& ey) {
  const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z, xy = q.x * q.y, xz = q.x * q.z,
               yz = q.y * q.z, wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  ex = {1 - 2 * (yy + zz), 2 * (xy + wz), 2 * (xz - wy)};
  ey = {2 * (xy - wz), 1 - 2 * (xx + zz), 2 * (yz + wx)};
}
/// The rotation matrix of a unit quaternion.
inline M33 rotation_matrix(Quat q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  M33 r;
  r.a[0] = 1 - 2 * (y * y + z * z);
  r.a[1] = 2 * (x * y - w * z);
  r.a[2] = 2 * (x * z + w * y);
  r.a[3] = 2 * (x * y + w * z);
  r.a[4] = 1 - 2 * (x * x + z * z);
  r.a[5] = 2 * (y * z - w * x);
  r.a[6] = 2 * (x * z - w * y);
  r.a[7] = 2 * (y * z + w * x);
  r.a[8] = 1 - 2 * (x * x + y * y);
  return r;
}

}  // namespace fragkit::sim
