// Four-lane double vectors for the engine's block kernels (beam_block.cpp,
// contact_block.cpp): GCC vector extensions (elementwise + - * /, ?: as a select) and
// 3-vector / quaternion types over them. Without AVX the compiler splits a vector into
// SSE2 pairs; the AVX paths only move data (same values either way).
#pragma once

#include <cmath>
#include <cstdint>

#include "fragkit/sim/vector3.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#endif

// 32-byte vectors passed between these inline helpers and the kernels in the same file
// only: the ABI note for builds without AVX does not apply
#pragma GCC diagnostic ignored "-Wpsabi"

namespace fragkit::sim::simd4 {

/// Four doubles, one beam or pair per lane.
typedef double vd __attribute__((vector_size(4 * sizeof(double))));

inline vd vsqrt(const vd& a) {
#if defined(__AVX__)
  return _mm256_sqrt_pd(a);
#else
  return vd{std::sqrt(a[0]), std::sqrt(a[1]), std::sqrt(a[2]), std::sqrt(a[3])};
#endif
}

#if defined(__AVX__)
// rows a, b, c, d of a 4x4 block -> its columns
inline void transpose(__m256d a, __m256d b, __m256d c, __m256d d, vd& c0, vd& c1, vd& c2, vd& c3) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b),
                t1 = _mm256_unpackhi_pd(a, b);  // a0 b0 a2 b2, a1 b1 a3 b3
  const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
  c0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  c1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  c2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  c3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}
#endif

struct W3 {
  vd x, y, z;
};
inline W3 operator+(const W3& a, const W3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline W3 operator-(const W3& a, const W3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline W3 operator-(const W3& a) { return {-a.x, -a.y, -a.z}; }
inline W3 operator*(const vd& s, const W3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline W3 operator*(double s, const W3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline vd dot(const W3& a, const W3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline W3 cross(const W3& a, const W3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
struct WQ {
  vd w, x, y, z;
};
// as mul(Quat, Quat) and frame_axes (vector3.hpp)
inline WQ mul(const WQ& a, const WQ& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline void frame_axes(const WQ& q, W3& ex, W3& ey) {
  const vd xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z, xy = q.x * q.y, xz = q.x * q.z,
           yz = q.y * q.z, wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  ex = {1 - 2 * (yy + zz), 2 * (xy + wz), 2 * (xz - wy)};
  ey = {2 * (xy - wz), 1 - 2 * (xx + zz), 2 * (yz + wx)};
}

#if defined(__AVX__)
/// (x, y, z, 0) of a V3: its three doubles, never the bytes after it.
inline __m256d load_row(const V3& v) {
  return _mm256_maskload_pd(&v.x, _mm256_set_epi64x(0, -1, -1, -1));
}
#endif

/// The four consecutive rows p[0..3] as lane vectors, and back.
inline W3 load4(const V3* p) {
  W3 out;
#if defined(__AVX__)
  vd unused;
  transpose(load_row(p[0]), load_row(p[1]), load_row(p[2]), load_row(p[3]), out.x, out.y, out.z,
            unused);
#else
  for (int l = 0; l < 4; ++l) out.x[l] = p[l].x, out.y[l] = p[l].y, out.z[l] = p[l].z;
#endif
  return out;
}
inline void store4(V3* p, const W3& a) {
  for (int l = 0; l < 4; ++l) p[l] = {a.x[l], a.y[l], a.z[l]};
}
inline WQ load4(const Quat* q) {
  WQ out;
#if defined(__AVX__)
  transpose(_mm256_loadu_pd(&q[0].w), _mm256_loadu_pd(&q[1].w), _mm256_loadu_pd(&q[2].w),
            _mm256_loadu_pd(&q[3].w), out.w, out.x, out.y, out.z);
#else
  for (int l = 0; l < 4; ++l)
    out.w[l] = q[l].w, out.x[l] = q[l].x, out.y[l] = q[l].y, out.z[l] = q[l].z;
#endif
  return out;
}
inline void store4(Quat* q, const WQ& a) {
#if defined(__AVX__)
  vd r0, r1, r2, r3;
  transpose(a.w, a.x, a.y, a.z, r0, r1, r2, r3);
  _mm256_storeu_pd(&q[0].w, r0);
  _mm256_storeu_pd(&q[1].w, r1);
  _mm256_storeu_pd(&q[2].w, r2);
  _mm256_storeu_pd(&q[3].w, r3);
#else
  for (int l = 0; l < 4; ++l) q[l] = {a.w[l], a.x[l], a.y[l], a.z[l]};
#endif
}
inline vd load4(const double* p) { return vd{p[0], p[1], p[2], p[3]}; }

}  // namespace fragkit::sim::simd4
