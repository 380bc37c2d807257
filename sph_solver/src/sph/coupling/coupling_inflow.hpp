#pragma once
// One-way coupling inflow: the far field's wave at the coupling section x_c, read from coupling.h5
// (schema owc-coupling/1, coupling/SCHEMA.md) and interpolated in time with monotone piecewise-cubic
// Hermite polynomials (Fritsch & Carlson 1980): smooth between the far-field samples, which are far
// sparser than SPH steps, and free of the overshoot a plain cubic spline adds at a steep crest.
// Velocities are the water-only profile: cells above the top water cell (alpha >= 0.9; the interface cells
// are a mixture with the air) carry that cell's velocity, so nothing air-side is imposed. Optionally the water
// cells above a height z_ref take u(z_ref, t) cosh(kz)/cosh(k z_ref) instead of their own u (README, coupled
// flume: interFoam's u is 30-40 % below the wave's in the band under the trough).
#include <limits>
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
  // A copy whose water cells above z_ref (m above the bed) take u(z_ref, t) cosh(kz)/cosh(k z_ref), k = 2 pi over
  // the file's linear wavelength: the shape, not the size, of the velocity there comes from linear theory.
  std::shared_ptr<const CouplingInflow> with_linear_shape_above(double z_ref) const;
  double linear_shape_above() const { return z_linear_; }  // +inf: the far field's u in every water cell
  const CouplingMeta& meta() const { return meta_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  CouplingMeta meta_;
  double t_end_ = 0;
  MonotoneCubic eta_, flux_;
  std::vector<double> ts_;                // sample times with the implied t = 0
  std::vector<double> z_;                 // cell centres above the bed
  std::vector<double> u_raw_;             // the file's u, (nt, nz), and the index of each sample's top water cell
  std::vector<std::size_t> top_;
  double z_linear_ = std::numeric_limits<double>::infinity();
  std::vector<MonotoneCubic> u_;          // one interpolant per cell

  void build_profile();
};

}  // namespace sph
