#pragma once
// Small fixed-size vector and symmetric-tensor types shared by every module.
// Plain aggregates: no hidden state, trivially copyable (they travel in MPI buffers).
#include <array>
#include <cmath>

namespace jamflow {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr double& operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
  constexpr double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
  constexpr Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  constexpr Vec3& operator*=(double s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
};

constexpr Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
constexpr Vec3 operator/(Vec3 a, double s) { return a *= (1.0 / s); }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
constexpr double norm2(const Vec3& a) { return dot(a, a); }

/// Symmetric 3x3 tensor, stored xx, xy, xz, yy, yz, zz.
struct SymTensor {
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;

  constexpr SymTensor& operator+=(const SymTensor& o) {
    xx += o.xx;
    xy += o.xy;
    xz += o.xz;
    yy += o.yy;
    yz += o.yz;
    zz += o.zz;
    return *this;
  }
  constexpr SymTensor& operator*=(double s) {
    xx *= s;
    xy *= s;
    xz *= s;
    yy *= s;
    yz *= s;
    zz *= s;
    return *this;
  }
  constexpr double trace() const { return xx + yy + zz; }
  constexpr std::array<double, 6> as_array() const { return {xx, xy, xz, yy, yz, zz}; }
};

constexpr SymTensor operator+(SymTensor a, const SymTensor& b) { return a += b; }
constexpr SymTensor operator*(double s, SymTensor a) { return a *= s; }

/// sym(a (x) b) = (a b^T + b a^T)/2.
constexpr SymTensor sym_outer(const Vec3& a, const Vec3& b) {
  return {a.x * b.x, 0.5 * (a.x * b.y + a.y * b.x), 0.5 * (a.x * b.z + a.z * b.x),
          a.y * b.y, 0.5 * (a.y * b.z + a.z * b.y), a.z * b.z};
}

}  // namespace jamflow
