#pragma once
// Time series sampled during a run: pressure and velocity probes (Shepard-normalised kernel
// interpolation), free-surface elevation along a vertical line (kernel-volume threshold), the
// dam-break surge front, and the water overtopping a wall.
#include <string>
#include <vector>

#include "sph/sim/state.hpp"

namespace sph {

struct GaugeSeries {
  GaugeSpec spec;
  std::vector<double> t, value, value_z;  // value_z: vertical component (velocity, force)
  // Paddle logs: velocity, absorption correction, drift correction, absorption-gauge elevation.
  std::vector<double> velocity, correction, drift, eta_gauge;
  // ... and per body of the paddle (one; a layered paddle one per row, bottom up), sample by sample: the fluid's
  // force on it along the motion (N/m) and its velocity, so that the power it puts in is sum_b -F_b u_b.
  std::vector<std::size_t> layer_bodies;
  std::vector<double> layer_force, layer_velocity;  // layer_bodies.size() values per sample
};

class Gauges {
 public:
  // The scene's gauges, plus a paddle log for every wave-maker body.
  Gauges() = default;
  Gauges(const Scene& scene, const std::vector<Body>& bodies);
  // Every rank of a split run calls it and ends with the same samples: point gauges are computed on the
  // rank owning their x, wall forces are sums of per-rank parts, the surge front a maximum.
  void sample(const State& s);
  // Overtopping gauges: the water (m^3 per m of width at rest density) that crossed the vertical line through
  // the wall's middle above its mid-height in the step just taken, +x positive, added to the run's total; a particle
  // crossed if the line lies between its x at the start of the step (x0, which the symplectic and
  // predictor-corrector steps keep and the run sets for Verlet) and its x now. Every step after it.
  bool counts_overtopping() const { return any_overtopping_; }
  void accumulate_overtopping(const State& s);
  // The totals over all ranks, per gauge (every rank must call it), and their restore from a checkpoint
  // (rank 0 holds them, the others start from 0, so that the ranks' sum stays the total; one per gauge).
  std::vector<double> overtopped_totals(const State& s) const;
  void restore_overtopped(const std::vector<double>& totals, bool root);
  std::vector<GaugeSeries>& series() { return series_; }
  const std::vector<GaugeSeries>& series() const { return series_; }
  bool empty() const { return series_.empty(); }

  // Free-surface z along the vertical line at x: the highest level where the fluid's kernel-volume sum
  // reaches 0.5 (half-supported, the free surface), linearly interpolated; NaN if no fluid there.
  static double surface_level(const State& s, double x);
  // The same on every rank of a split run: computed by the rank owning x (its halo covers the kernel
  // support) and shared. Every rank must call it.
  static double surface_level_global(const State& s, double x);

 private:
  std::vector<GaugeSeries> series_;
  std::vector<double> overtopped_;  // per gauge, this rank's part of the overtopped volume (0: other kinds)
  bool any_overtopping_ = false;
  bool any_paddle_ = false;
};

}  // namespace sph
