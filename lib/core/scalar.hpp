#pragma once
// Scalar-generic math. Every model is a template over its scalar type S (double for the
// Runge–Kutta right-hand side, taylor::Var when the Taylor engine traces the model into a tape,
// dual numbers for gradients). Models call trajopt::sm::sqrt(x) etc.; the call resolves to std::
// for arithmetic types and, by argument-dependent lookup, to the scalar type's own overload.
#include <cmath>

namespace trajopt::sm {

template <class S> inline S sqrt(const S& x) { using std::sqrt; return sqrt(x); }
template <class S> inline S exp(const S& x) { using std::exp; return exp(x); }
template <class S> inline S log(const S& x) { using std::log; return log(x); }
template <class S> inline S sin(const S& x) { using std::sin; return sin(x); }
template <class S> inline S cos(const S& x) { using std::cos; return cos(x); }
template <class S> inline S tan(const S& x) { using std::tan; return tan(x); }
template <class S> inline S asin(const S& x) { using std::asin; return asin(x); }
template <class S> inline S acos(const S& x) { using std::acos; return acos(x); }
template <class S> inline S atan(const S& x) { using std::atan; return atan(x); }
template <class S> inline S atan2(const S& y, const S& x) { using std::atan2; return atan2(y, x); }
template <class S> inline S pow(const S& x, double a) { using std::pow; return pow(x, a); }
template <class S> inline S square(const S& x) { return x * x; }

}  // namespace trajopt::sm
