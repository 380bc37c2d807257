#pragma once
// Time series sampled during a run: pressure and velocity probes (Shepard-normalised kernel
// interpolation), free-surface elevation along a vertical line (kernel-volume threshold), and the
// dam-break surge front.
#include <string>
#include <vector>

#include "sph/sim/state.hpp"

namespace sph {

struct GaugeSeries {
  GaugeSpec spec;
  std::vector<double> t, value, value_z;  // value_z: vertical velocity for velocity gauges
};

class Gauges {
 public:
  explicit Gauges(const Scene& scene);
  void sample(const State& s);
  std::vector<GaugeSeries>& series() { return series_; }
  const std::vector<GaugeSeries>& series() const { return series_; }
  bool empty() const { return series_.empty(); }

  // Free-surface z along the vertical line at x: the highest level where the fluid's kernel-volume sum
  // reaches 0.5 (half-supported, the free surface), linearly interpolated; NaN if no fluid there.
  static double surface_level(const State& s, double x);

 private:
  std::vector<GaugeSeries> series_;
};

}  // namespace sph
