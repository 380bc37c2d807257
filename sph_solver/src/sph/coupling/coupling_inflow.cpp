#include "sph/coupling/coupling_inflow.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>
#include <utility>

#include "sph/io/hdf5_file.hpp"

namespace sph {

MonotoneCubic::MonotoneCubic(std::vector<double> t, std::vector<double> y)
    : t_(std::move(t)), y_(std::move(y)), slope_(t_.size(), 0) {
  const std::size_t n = t_.size();
  if (n < 2) return;
  std::vector<double> delta(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) delta[i] = (y_[i + 1] - y_[i]) / (t_[i + 1] - t_[i]);
  // Interior slopes: zero at a local extremum, else the weighted harmonic mean of the neighbouring secants
  // (Fritsch & Butland 1984), which keeps every interval monotone; one-sided secants at the ends.
  slope_[0] = delta[0];
  slope_[n - 1] = delta[n - 2];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (delta[i - 1] * delta[i] <= 0) continue;
    const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
    const double w0 = 2 * h1 + h0, w1 = h1 + 2 * h0;
    slope_[i] = (w0 + w1) / (w0 / delta[i - 1] + w1 / delta[i]);
  }
}

std::size_t MonotoneCubic::interval(const std::vector<double>& t, double at) {
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(it - t.begin() - 1, 0, static_cast<std::ptrdiff_t>(t.size()) - 2));
}

double MonotoneCubic::operator()(double t) const {
  if (t_.empty()) return 0;
  if (t <= t_.front()) return y_.front();
  if (t >= t_.back()) return y_.back();
  const std::size_t i = interval(t_, t);
  const double h = t_[i + 1] - t_[i], s = (t - t_[i]) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * y_[i] + (s3 - 2 * s2 + s) * h * slope_[i] + (-2 * s3 + 3 * s2) * y_[i + 1] +
         (s3 - s2) * h * slope_[i + 1];
}

std::shared_ptr<const CouplingInflow> CouplingInflow::load(const std::string& path) {
  auto c = std::make_shared<CouplingInflow>();
  c->path_ = path;
  const H5File f = H5File::open(path);
  CouplingMeta& m = c->meta_;
  m.schema = f.attr_string("schema");
  if (m.schema != "owc-coupling/1")
    throw IoError(path + ": schema \"" + m.schema + "\", expected \"owc-coupling/1\" (coupling/SCHEMA.md)");
  m.depth = f.attr_double("depth");
  m.x_c = f.attr_double("x_c");
  m.x_c_requested = f.attr_double("x_c_requested");
  m.wave_height = f.attr_double("wave_height");
  m.wave_period = f.attr_double("wave_period");
  m.wavelength = f.attr_double("wavelength");
  m.sample_interval = f.attr_double("sample_interval");
  const double cells_per_wavelength = f.attr_double("cells_per_wavelength");
  m.cell_length = m.wavelength / cells_per_wavelength;
  m.source_case_hash = f.attr_string("source_case_hash");
  // What the paddle and the scene checks compute from: each a finite number, sizes above zero.
  for (const auto& [name, v, positive] : {std::tuple{"depth", m.depth, true}, {"x_c", m.x_c, false},
                                          {"x_c_requested", m.x_c_requested, false}, {"wave_height", m.wave_height, true},
                                          {"wave_period", m.wave_period, true}, {"wavelength", m.wavelength, true},
                                          {"sample_interval", m.sample_interval, true},
                                          {"cells_per_wavelength", cells_per_wavelength, true}})
    if (!std::isfinite(v) || (positive && !(v > 0)))
      throw IoError(path + ": attribute " + name + " = " + (std::ostringstream() << v).str() + "; valid: a finite number" +
                    (positive ? " > 0" : "") + " (coupling/SCHEMA.md)");

  std::vector<double> t = f.read<double>("t");
  const std::vector<double> z = f.read<double>("z"), eta = f.read<double>("eta"), q = f.read<double>("Q");
  const std::vector<double> u = f.read<double>("u"), alpha = f.read<double>("alpha");
  const std::size_t nt = t.size(), nz = z.size();
  if (nt < 2 || nz < 1 || eta.size() != nt || q.size() != nt || u.size() != nt * nz || alpha.size() != nt * nz)
    throw IoError(path + ": datasets t, z, eta, Q, u, alpha have inconsistent shapes (sizes " + std::to_string(nt) + ", " +
                  std::to_string(nz) + ", " + std::to_string(eta.size()) + ", " + std::to_string(q.size()) + ", " +
                  std::to_string(u.size()) + ", " + std::to_string(alpha.size()) + "); valid: at least 2 times t and 1 height z, "
                  "eta and Q one value per t, u and alpha one per t and z (coupling/SCHEMA.md)");
  for (std::size_t i = 1; i < nt; ++i)
    if (!(t[i] > t[i - 1])) throw IoError(path + ": t is not increasing at sample " + std::to_string(i));
  if (!(t[0] > 0)) throw IoError(path + ": t must start after 0 (the state at t = 0 is still water)");
  if (!std::isfinite(t.back())) throw IoError(path + ": t is not finite at its last sample");
  for (std::size_t k = 0; k < nz; ++k)
    if (!std::isfinite(z[k]) || (k > 0 && !(z[k] > z[k - 1])))
      throw IoError(path + ": z must be finite and increasing (cell centres from the bed up); it is not at cell " + std::to_string(k));
  const std::pair<const char*, const std::vector<double>*> fields[] = {{"eta", &eta}, {"Q", &q}, {"u", &u}, {"alpha", &alpha}};
  for (const auto& [name, v] : fields)
    for (std::size_t i = 0; i < v->size(); ++i)
      if (!std::isfinite((*v)[i]))
        throw IoError(path + ": dataset " + name + " is not finite at sample " + std::to_string(name[0] == 'u' || name[0] == 'a' ? i / nz : i) +
                      " (a diverged far-field run?)");
  // The far field starts from still water at t = 0: that sample is implied, not stored.
  std::vector<double> ts{0.0};
  ts.insert(ts.end(), t.begin(), t.end());
  auto with_rest = [](std::vector<double> v) { v.insert(v.begin(), 0.0); return v; };
  c->t_end_ = ts.back();
  c->eta_ = MonotoneCubic(ts, with_rest(eta));
  c->flux_ = MonotoneCubic(ts, with_rest(q));
  c->z_ = z;
  c->ts_ = std::move(ts);
  c->u_raw_ = u;
  // Water-only profile: above the top cell that is water (alpha >= kWater) each cell takes that cell's velocity.
  // interFoam's interface cells carry the air's velocity mixed in: at T = 4 s, H = 2 m their u reached -3.8 m/s
  // (alpha 0.5-0.9) where the water cells below stayed within -1.9 ... +2.3 m/s, and a layered paddle row that
  // followed them sheared the paddle's top until the SPH went unstable.
  constexpr double kWater = 0.9;
  c->top_.assign(nt, 0);
  for (std::size_t i = 0; i < nt; ++i)
    for (std::size_t k = 0; k < nz; ++k)
      if (alpha[i * nz + k] >= kWater) c->top_[i] = k;
  c->build_profile();
  return c;
}

std::shared_ptr<const CouplingInflow> CouplingInflow::with_linear_shape_above(double z_ref) const {
  auto c = std::make_shared<CouplingInflow>(*this);
  c->z_linear_ = z_ref;
  c->build_profile();
  return c;
}

void CouplingInflow::build_profile() {
  const std::size_t nt = top_.size(), nz = z_.size();
  const double k = 2 * 3.141592653589793 / meta_.wavelength;  // the file's linear wavelength at its period
  // u at z_ref from the two cells around it, as u() interpolates (the bottom cell's below it); the cells it
  // shapes are those above it.
  const double z_ref = std::max(z_linear_, z_.front());
  std::size_t below = 0;
  double w = 0;
  if (nz > 1 && std::isfinite(z_ref)) {
    below = MonotoneCubic::interval(z_, z_ref);
    w = std::clamp((z_ref - z_[below]) / (z_[below + 1] - z_[below]), 0.0, 1.0);
  }
  std::vector<std::vector<double>> col(nz, std::vector<double>(nt + 1, 0.0));
  for (std::size_t i = 0; i < nt; ++i) {
    const double* ui = &u_raw_[i * nz];
    const double u_ref = nz < 2 ? ui[0] : (1 - w) * ui[below] + w * ui[below + 1];
    for (std::size_t j = 0; j < nz; ++j) {
      const std::size_t from = std::min(j, top_[i]);
      col[j][i + 1] = z_[from] > z_ref ? u_ref * std::cosh(k * z_[from]) / std::cosh(k * z_ref) : ui[from];
    }
  }
  u_.clear();
  u_.reserve(nz);
  for (std::size_t j = 0; j < nz; ++j) u_.emplace_back(ts_, std::move(col[j]));
}

double CouplingInflow::u(double t, double z) const {
  if (z <= z_.front()) return u_.front()(t);
  if (z >= z_.back()) return u_.back()(t);
  const std::size_t k = MonotoneCubic::interval(z_, z);
  const double w = (z - z_[k]) / (z_[k + 1] - z_[k]);
  return (1 - w) * u_[k](t) + w * u_[k + 1](t);
}

}  // namespace sph
