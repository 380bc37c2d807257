#pragma once
// The kernel choice: a run-time name mapped to the compile-time kernel types the pair loop is built for.
#include <string>
#include <string_view>

#include "sph/kernels/cubic_spline.hpp"
#include "sph/kernels/quadratic_kernel.hpp"
#include "sph/kernels/wendland_c2.hpp"

namespace sph {

enum class KernelKind { Quadratic, WendlandC2, CubicSpline };

inline constexpr const char* kernel_names = "quadratic, wendland_c2, cubic_spline";

// Calls f with a constructed kernel object of the chosen type.
template <class F>
decltype(auto) with_kernel(KernelKind k, real h, F&& f) {
  switch (k) {
    case KernelKind::WendlandC2: return f(WendlandC2(h));
    case KernelKind::CubicSpline: return f(CubicSpline(h));
    case KernelKind::Quadratic: break;
  }
  return f(QuadraticKernel(h));
}

}  // namespace sph
