#include "sph/boundaries/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

#include "sph/core/cell_grid.hpp"

namespace sph {

namespace {

// Lattice points (centres of dp cells) inside a region, anchored at the region's own lower-left corner.
std::vector<Point> lattice_in(const Region& r, double dp) {
  Point lo = r.min, hi = r.max;
  if (r.shape == Region::Shape::Polygon) {
    lo = hi = r.polygon.front();
    for (const Point& p : r.polygon) {
      lo = {std::min(lo.x, p.x), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.z, p.z)};
    }
  }
  // Round the count so a box whose size is a multiple of dp gets exactly that many particles.
  const long nx = std::max(1L, std::lround((hi.x - lo.x) / dp));
  const long nz = std::max(1L, std::lround((hi.z - lo.z) / dp));
  std::vector<Point> pts;
  for (long i = 0; i < nx; ++i)
    for (long k = 0; k < nz; ++k) {
      const Point p{lo.x + (i + 0.5) * dp, lo.z + (k + 0.5) * dp};
      if (r.shape == Region::Shape::Box || r.contains(p.x, p.z)) pts.push_back(p);
    }
  return pts;
}

// A uniform number in [-1, 1) from an integer (splitmix64): the same jitter on every machine and thread count.
double hash_unit(std::uint64_t k) {
  k += 0x9E3779B97F4A7C15ull;
  k = (k ^ (k >> 30)) * 0xBF58476D1CE4E5B9ull;
  k = (k ^ (k >> 27)) * 0x94D049BB133111EBull;
  k ^= k >> 31;
  return static_cast<double>(k >> 11) * 0x1.0p-52 - 1.0;
}

// Open-top container: `layers` rows outside the inner faces min.x, max.x (sides) and min.z (bottom).
std::vector<Point> tank_points(const Region& r, int layers, double dp) {
  std::vector<Point> pts;
  const long nx = std::max(1L, std::lround((r.max.x - r.min.x) / dp));
  const double sx = (r.max.x - r.min.x) / nx;  // bottom spacing that closes the span exactly
  const long nz = std::max(1L, std::lround((r.max.z - r.min.z) / dp));
  for (int k = 0; k < layers; ++k) {
    const double off = (k + 0.5) * dp;
    for (long i = 0; i < nx; ++i) pts.push_back({r.min.x + (i + 0.5) * sx, r.min.z - off});
    for (long j = -layers; j < nz; ++j) {
      const double z = r.min.z + (j + 0.5) * dp;
      pts.push_back({r.min.x - off, z});
      pts.push_back({r.max.x + off, z});
    }
  }
  return pts;
}

}  // namespace

// A piston paddle: `layers` columns behind its face (the box's max x), so that it keeps its thickness in
// particles at any dp.
std::vector<Point> piston_points(const Region& r, int layers, double dp) {
  std::vector<Point> pts;
  const long nz = std::max(1L, std::lround((r.max.z - r.min.z) / dp));
  for (int k = 0; k < layers; ++k)
    for (long j = 0; j < nz; ++j) pts.push_back({r.max.x - (k + 0.5) * dp, r.min.z + (j + 0.5) * dp});
  return pts;
}

int wall_bodies(const WallSpec& w, double dp) {
  if (w.motion.type == MotionSpec::Type::None) return 0;
  const PistonSpec& ps = w.motion.piston;
  if (w.motion.type == MotionSpec::Type::Piston && ps.theory == PistonSpec::Theory::Coupled &&
      ps.coupling_mode == PistonSpec::CouplingMode::Profile)
    return static_cast<int>(std::max(1L, std::lround((w.region.max.z - w.region.min.z) / dp)));
  return 1;
}

int paddle_row(const WallSpec& w, double z, double dp) {
  return static_cast<int>(std::clamp(std::floor((z - w.region.min.z) / dp), 0.0, wall_bodies(w, dp) - 1.0));
}

std::vector<Point> wall_points(const WallSpec& w, double dp) {
  if (w.motion.type == MotionSpec::Type::Piston) return piston_points(w.region, w.layers, dp);
  return w.region.shape == Region::Shape::Tank ? tank_points(w.region, w.layers, dp) : lattice_in(w.region, dp);
}

BuiltParticles build_particles(const Scene& sc) {
  BuiltParticles out;
  ParticleStore& p = out.particles;
  const double dp = sc.dp;
  const real m = static_cast<real>(sc.physics.eos.rho0 * dp * dp);

  std::vector<Point> walls;
  std::vector<std::uint16_t> wall_body;
  std::vector<Kind> wall_kind;
  std::vector<std::uint16_t> wall_index;
  std::uint16_t body = 0;
  for (std::size_t wi = 0; wi < sc.walls.size(); ++wi) {
    const WallSpec& w = sc.walls[wi];
    const int bodies = wall_bodies(w, dp);
    const bool moving = bodies > 0;
    const std::uint16_t first = static_cast<std::uint16_t>(body + 1);
    body = static_cast<std::uint16_t>(body + bodies);
    for (const Point& q : wall_points(w, dp)) {
      walls.push_back(q);
      wall_body.push_back(!moving ? 0 : bodies == 1 ? first : static_cast<std::uint16_t>(first + paddle_row(w, q.z, dp)));
      wall_kind.push_back(moving ? Kind::Moving : Kind::Wall);
      wall_index.push_back(static_cast<std::uint16_t>(wi + 1));
    }
  }
  // Fluid lattice points closer than 0.75 dp to a wall particle are inside the wall and dropped.
  const double cell = dp;
  std::map<std::pair<long, long>, std::vector<std::size_t>> bins;
  auto key = [&](double x, double z) { return std::make_pair(std::lround(std::floor(x / cell)), std::lround(std::floor(z / cell))); };
  for (std::size_t i = 0; i < walls.size(); ++i) bins[key(walls[i].x, walls[i].z)].push_back(i);
  auto near_wall = [&](const Point& q) {
    const auto [cx, cz] = key(q.x, q.z);
    for (long a = -1; a <= 1; ++a)
      for (long b = -1; b <= 1; ++b) {
        auto it = bins.find({cx + a, cz + b});
        if (it == bins.end()) continue;
        for (std::size_t i : it->second)
          if (std::hypot(walls[i].x - q.x, walls[i].z - q.z) < 0.75 * dp) return true;
      }
    return false;
  };
  std::vector<Point> fluid;
  std::vector<double> surface;  // of each fluid point's region
  std::uint64_t lattice_index = 0;
  for (const Region& r : sc.fluid)
    for (Point q : lattice_in(r, dp)) {
      ++lattice_index;
      if (r.jitter > 0) {
        q.x += r.jitter * dp * hash_unit(2 * lattice_index);
        q.z += r.jitter * dp * hash_unit(2 * lattice_index + 1);
      }
      if (!near_wall(q)) {
        fluid.push_back(q);
        surface.push_back(r.surface);
      }
    }

  // Hydrostatic start: density from the depth below the fluid top of the particle's own column
  // (columns dp wide), so that a dam-break column and a still tank start in equilibrium; a region with a
  // named surface measures from it instead (its column top is taken half a particle below it).
  std::map<long, double> top;
  for (std::size_t i = 0; i < fluid.size(); ++i) {
    const Point& q = fluid[i];
    const double column_top = std::isnan(surface[i]) ? q.z : surface[i] - 0.5 * dp;
    const long c = std::lround(std::floor(q.x / dp));
    auto it = top.find(c);
    if (it == top.end() || column_top > it->second) top[c] = column_top;
  }
  const TaitEOS& eos = sc.physics.eos;
  const double g = std::hypot(sc.physics.gx, sc.physics.gz);
  auto hydrostatic = [&](const Point& q) {
    // A wall particle takes the top of the nearest fluid column within one kernel support, if any.
    const long c = std::lround(std::floor(q.x / dp));
    const long reach = static_cast<long>(std::ceil(2 * sc.physics.h / dp)) + 1;
    double t = -INFINITY;
    for (long k = -reach; k <= reach; ++k) {
      auto it = top.find(c + k);
      if (it != top.end()) t = std::max(t, it->second);
    }
    if (!std::isfinite(t) || q.z > t) return eos.rho0;
    const double depth = t + 0.5 * dp - q.z;
    return static_cast<real>(eos.density(static_cast<real>(eos.rho0 * g * depth)));
  };
  for (const Point& q : fluid) p.push(q.x, q.z, m, hydrostatic(q), Kind::Fluid);
  for (std::size_t i = 0; i < walls.size(); ++i) p.push(walls[i].x, walls[i].z, m, hydrostatic(walls[i]), wall_kind[i], wall_body[i], wall_index[i]);
  out.n_fluid = fluid.size();
  out.n_boundary = walls.size();
  return out;
}

}  // namespace sph
