#include "sph/gauges/gauges.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sph {

Gauges::Gauges(const Scene& scene, const std::vector<Body>& bodies) {
  for (const auto& g : scene.gauges) {
    series_.emplace_back();
    series_.back().spec = g;
  }
  for (const auto& g : series_) any_overtopping_ |= g.spec.kind == GaugeSpec::Kind::Overtopping;
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    if (!bodies[b].piston || bodies[b].gauge_body != b) continue;  // a layered paddle logs its gauge layer
    GaugeSpec spec;
    spec.name = bodies[b].name;
    spec.kind = GaugeSpec::Kind::Paddle;
    spec.wall = static_cast<int>(b);
    spec.position = {bodies[b].face_x, 0};
    series_.emplace_back();
    series_.back().spec = spec;
    for (std::size_t l = 1; l < bodies.size(); ++l)
      if (bodies[l].piston && bodies[l].gauge_body == b) series_.back().layer_bodies.push_back(l);
    any_paddle_ = true;
  }
  // One per series, paddle logs included: the checkpoint stores and checks one value per series.
  overtopped_.assign(series_.size(), 0.0);
}

double Gauges::surface_level(const State& s, double x) {
  const Scene& sc = *s.scene;
  const double step = 0.25 * sc.dp, thin = 2 * s.physics.h;
  // Scan downwards from the top for crossings of 0.5. A crossing with fluid below it for at least 2h is the
  // free surface; a layer thinner than that (spray, drops, a jet tip) is skipped if there is fluid further
  // down: read as the surface it biases the level upwards, and an absorbing paddle reacting to it walks away.
  // With nothing below (a thin film on the bed), the lowest thin layer is the surface.
  double prev_z = NAN, prev_v = 0, candidate = NAN, thin_layer = NAN;
  for (double z = sc.domain_max.z; z >= sc.domain_min.z; z -= step) {
    const real v = sample_point(s.physics, s.grid, s.p, x, z).volume_sum;
    if (std::isnan(candidate)) {
      if (v >= 0.5f) candidate = std::isnan(prev_z) ? z : z + (prev_z - z) * (v - 0.5) / (v - prev_v);
    } else if (v < 0.5f) {
      thin_layer = candidate;
      candidate = NAN;
    } else if (candidate - z >= thin) {
      return candidate;
    }
    prev_z = z;
    prev_v = v;
  }
  return std::isnan(candidate) ? thin_layer : candidate;
}

double Gauges::surface_level_global(const State& s, double x) {
  if (!s.slabs) return surface_level(s, x);
  return s.slabs->comm().sum(s.slabs->owns_x(x) ? surface_level(s, x) : 0.0);
}

void Gauges::accumulate_overtopping(const State& s) {
  for (std::size_t k = 0; k < series_.size(); ++k) {
    const GaugeSpec& g = series_[k].spec;
    if (g.kind != GaugeSpec::Kind::Overtopping) continue;
    // Fluid at the line above the wall's mid-height has gone over the wall, or an impact pushed it into the
    // top rows (it counts when it comes back out on either side); under a lip the water passes below the
    // wall, and into its bottom rows at most. The water is counted by its mass, at rest density m / rho0.
    const double line = g.position.x, above = g.count_above;
    const double per_kg = 1.0 / s.physics.eos.rho0;
    double crossed = 0;
    for (std::size_t i = s.owned_begin(); i < s.owned_end(); ++i) {
      if (s.p.kind[i] != Kind::Fluid || s.p.z[i] <= above) continue;
      const double x = s.p.x[i], before = s.p.x0[i];
      if ((before < line) != (x < line)) crossed += (x >= line ? 1.0 : -1.0) * s.p.mass[i] * per_kg;
    }
    overtopped_[k] += crossed;
  }
}

std::vector<double> Gauges::overtopped_totals(const State& s) const {
  std::vector<double> total = overtopped_;
  if (s.slabs && !total.empty()) s.slabs->comm().sum(total.data(), static_cast<int>(total.size()));
  return total;
}

void Gauges::restore_overtopped(const std::vector<double>& totals, bool root) {
  for (std::size_t k = 0; k < totals.size(); ++k) overtopped_[k] = root ? totals[k] : 0.0;
}

void Gauges::sample(const State& s) {
  // Two values per gauge (value, value_z or the paddle's gauge elevation), each computed where the data is
  // and zero elsewhere, then summed over ranks in one reduction; the surge front is a maximum.
  const auto here = [&](double x) { return !s.slabs || s.slabs->owns_x(x); };
  std::vector<double> v(2 * series_.size(), 0.0);
  // The paddles' forces per body, summed over ranks with the rest (after the two values per gauge).
  if (any_paddle_) {
    const std::vector<Vec2> f = body_forces(s.physics, s.grid, s.p, s.scratch.wall_rho_other, s.bodies.size(),
                                               s.owned_begin(), s.owned_end());
    for (std::size_t b = 0; b < s.bodies.size(); ++b)
      v.push_back(f[b].x * s.bodies[b].motion.direction.x + f[b].z * s.bodies[b].motion.direction.z);
  }
  const double* body_force = v.data() + 2 * series_.size();
  double front = -std::numeric_limits<double>::infinity();
  bool any_front = false;
  for (std::size_t k = 0; k < series_.size(); ++k) {
    const GaugeSpec& g = series_[k].spec;
    switch (g.kind) {
      case GaugeSpec::Kind::Pressure:
        if (here(g.position.x)) v[2 * k] = sample_point(s.physics, s.grid, s.p, g.position.x, g.position.z).pressure;
        break;
      case GaugeSpec::Kind::Velocity:
        if (here(g.position.x)) {
          const PointSample ps = sample_point(s.physics, s.grid, s.p, g.position.x, g.position.z);
          v[2 * k] = ps.vx;
          v[2 * k + 1] = ps.vz;
        }
        break;
      case GaugeSpec::Kind::Elevation:
        if (here(g.position.x)) v[2 * k] = surface_level(s, g.position.x) - g.still_water_level;
        break;
      case GaugeSpec::Kind::Force: {
        // Ghost particles carry no wall number, so each rank sums over the wall particles it owns.
        const Vec2 f = wall_force(s.physics, s.grid, s.p, s.scratch.wall_rho_other, g.wall, g.seg_min.x, g.seg_min.z,
                                  g.seg_max.x, g.seg_max.z);
        v[2 * k] = f.x;
        v[2 * k + 1] = f.z;
        break;
      }
      case GaugeSpec::Kind::Paddle: {
        const Body& b = s.bodies[g.wall];
        const double xg = b.face_x + b.disp + b.piston->spec().gauge_distance;
        if (here(xg)) v[2 * k + 1] = surface_level(s, xg) - b.gauge_zero;
        break;
      }
      case GaugeSpec::Kind::Overtopping:
        v[2 * k] = overtopped_[k];  // each rank its part; the sum below is the total
        break;
      case GaugeSpec::Kind::SurgeFront:
        any_front = true;
        for (std::size_t i = s.owned_begin(); i < s.owned_end(); ++i)
          if (s.p.kind[i] == Kind::Fluid) front = std::max(front, s.p.x[i]);
        break;
    }
  }
  if (s.slabs) {
    s.slabs->comm().sum(v.data(), static_cast<int>(v.size()));
    if (any_front) front = s.slabs->comm().max(front);
  }
  for (std::size_t k = 0; k < series_.size(); ++k) {
    GaugeSeries& g = series_[k];
    double value = v[2 * k];
    const double vz = v[2 * k + 1];
    switch (g.spec.kind) {
      case GaugeSpec::Kind::Paddle: {
        const Body& b = s.bodies[g.spec.wall];
        const auto st = b.piston->state();
        // A layered paddle is logged as the piston displacing the same water: its wet layers' displaced
        // volume over the depth (its surface layer alone, wet only under crests, runs ahead of it).
        const PistonSpec& ps = b.piston->spec();
        value = ps.layered() ? b.displaced / ps.depth : b.disp;
        g.velocity.push_back(st.u);
        g.correction.push_back(st.correction);
        g.drift.push_back(st.drift);
        g.eta_gauge.push_back(vz);
        for (const std::size_t l : g.layer_bodies) {
          g.layer_force.push_back(body_force[l]);
          g.layer_velocity.push_back(s.bodies[l].piston->state().u);
        }
        break;
      }
      case GaugeSpec::Kind::SurgeFront:
        value = front + 0.5 * s.scene->dp - g.spec.origin;  // the fluid edge is half a particle beyond the centre
        break;
      default: break;
    }
    g.t.push_back(s.t);
    g.value.push_back(value);
    if (g.spec.kind == GaugeSpec::Kind::Velocity || g.spec.kind == GaugeSpec::Kind::Force) g.value_z.push_back(vz);
  }
}

}  // namespace sph
