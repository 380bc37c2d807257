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
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    if (!bodies[b].piston || bodies[b].gauge_body != b) continue;  // a layered paddle logs its gauge layer
    GaugeSpec spec;
    spec.name = bodies[b].name;
    spec.kind = GaugeSpec::Kind::Paddle;
    spec.wall = static_cast<int>(b);
    spec.position = {bodies[b].face_x, 0};
    series_.emplace_back();
    series_.back().spec = spec;
  }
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

void Gauges::sample(const State& s) {
  for (auto& g : series_) {
    double v = NAN, vz = NAN;
    switch (g.spec.kind) {
      case GaugeSpec::Kind::Pressure:
        v = sample_point(s.physics, s.grid, s.p, g.spec.position.x, g.spec.position.z).pressure;
        break;
      case GaugeSpec::Kind::Velocity: {
        const PointSample ps = sample_point(s.physics, s.grid, s.p, g.spec.position.x, g.spec.position.z);
        v = ps.vx;
        vz = ps.vz;
        break;
      }
      case GaugeSpec::Kind::Elevation: v = surface_level(s, g.spec.position.x) - g.spec.still_water_level; break;
      case GaugeSpec::Kind::Force: {
        const Vec2 f = wall_force(s.physics, s.grid, s.p, g.spec.wall, g.spec.seg_min.x, g.spec.seg_min.z,
                                  g.spec.seg_max.x, g.spec.seg_max.z);
        v = f.x;
        vz = f.z;
        break;
      }
      case GaugeSpec::Kind::Paddle: {
        const Body& b = s.bodies[g.spec.wall];
        const auto st = b.piston->state();
        v = b.disp;
        g.velocity.push_back(st.u);
        g.correction.push_back(st.correction);
        g.drift.push_back(st.drift);
        const PistonSpec& ps = b.piston->spec();
        g.eta_gauge.push_back(surface_level(s, b.face_x + b.disp + ps.gauge_distance) - b.gauge_zero);
        break;
      }
      case GaugeSpec::Kind::SurgeFront: {
        double front = -std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < s.p.size(); ++i)
          if (s.p.kind[i] == Kind::Fluid) front = std::max(front, s.p.x[i]);
        v = front + 0.5 * s.scene->dp - g.spec.origin;  // the fluid edge is half a particle beyond the centre
        break;
      }
    }
    g.t.push_back(s.t);
    g.value.push_back(v);
    if (g.spec.kind == GaugeSpec::Kind::Velocity || g.spec.kind == GaugeSpec::Kind::Force) g.value_z.push_back(vz);
  }
}

}  // namespace sph
