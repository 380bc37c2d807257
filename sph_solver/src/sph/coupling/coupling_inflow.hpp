#pragma once
// One-way coupling inflow: the far field's wave at the coupling section x_c, read from coupling.h5
// (schema owc-coupling/1, coupling/SCHEMA.md) and interpolated in time with monotone piecewise-cubic
// Hermite polynomials (Fritsch & Carlson 1980): smooth between the far-field samples, which are far
// sparser than SPH steps, and free of the overshoot a plain cubic spline adds at a steep crest.
// Velocities are the water-only profile: cells above the top water cell (alpha >= 0.9; the interface cells
// are a mixture with the air) carry that cell's velocity, so nothing air-side is imposed.
#include <memory>
#include <string>
#include <vector>

namespace sph {

struct CouplingMeta {
  double depth = 0, x_c = 0, x_c_requested = 0, wave_height = 0, wave_period = 0, wavelength = 0;
  double sample_interval = 0, cell_length = 0;
  std::string schema, source_case_hash;
};

// A monotone cubic Hermite interpolant of samples y(t) (t increasing).
class MonotoneCubic {
 public:
  MonotoneCubic() = default;
  MonotoneCubic(std::vector<double> t, std::vector<double> y);
  double operator()(double t) const;                 // clamped to the end values outside [t0, tn]
  // Same interpolation for a sample index range found once for several series on the same times.
  static std::size_t interval(const std::vector<double>& t, double at);

 private:
  std::vector<double> t_, y_, slope_;
};

class CouplingInflow {
 public:
  // Reads and checks the file (schema, shapes, increasing times); throws IoError naming the file.
  static std::shared_ptr<const CouplingInflow> load(const std::string& path);

  double eta(double t) const { return eta_(t); }     // free surface at x_c above still water (m)
  double flux(double t) const { return flux_(t); }   // Q = integral of alpha u dz (m^2/s)
  double u(double t, double z_above_bed) const;      // horizontal velocity of the water column (m/s)
  double t_end() const { return t_end_; }
  const CouplingMeta& meta() const { return meta_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  CouplingMeta meta_;
  double t_end_ = 0;
  MonotoneCubic eta_, flux_;
  std::vector<double> z_;                 // cell centres above the bed
  std::vector<MonotoneCubic> u_;          // one interpolant per cell
};

}  // namespace sph
