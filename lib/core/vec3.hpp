#pragma once
// A 3-vector over any scalar type (double, taylor::Var, duals). Eigen is used for fixed-size
// double states in the integrators; models use this tiny type so that they trace cleanly.
#include "core/scalar.hpp"

namespace trajopt {

template <class S>
struct Vec3 {
  S x{}, y{}, z{};

  Vec3() = default;
  Vec3(S x_, S y_, S z_) : x(std::move(x_)), y(std::move(y_)), z(std::move(z_)) {}

  // always_inline: GCC's flatten (the dual RK step, integrators/sensitivity.hpp) leaves these
  // out of line otherwise, compiled for the baseline instruction set.
  [[gnu::always_inline]] Vec3& operator+=(const Vec3& o) { x = x + o.x; y = y + o.y; z = z + o.z; return *this; }
  [[gnu::always_inline]] Vec3& operator-=(const Vec3& o) { x = x - o.x; y = y - o.y; z = z - o.z; return *this; }
};

template <class S> Vec3<S> operator+(const Vec3<S>& a, const Vec3<S>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class S> Vec3<S> operator-(const Vec3<S>& a, const Vec3<S>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class S> Vec3<S> operator-(const Vec3<S>& a) { return {-a.x, -a.y, -a.z}; }
template <class S, class K> Vec3<S> operator*(const K& k, const Vec3<S>& a) { return {k * a.x, k * a.y, k * a.z}; }
template <class S, class K> Vec3<S> operator*(const Vec3<S>& a, const K& k) { return {a.x * k, a.y * k, a.z * k}; }
template <class S, class K> Vec3<S> operator/(const Vec3<S>& a, const K& k) { return {a.x / k, a.y / k, a.z / k}; }

template <class S> S dot(const Vec3<S>& a, const Vec3<S>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class S> Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class S> S squared_norm(const Vec3<S>& a) { return dot(a, a); }
template <class S> S norm(const Vec3<S>& a) { return sm::sqrt(squared_norm(a)); }

}  // namespace trajopt
