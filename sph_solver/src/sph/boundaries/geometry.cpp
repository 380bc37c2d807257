#include "sph/boundaries/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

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
  if (r.shape != Region::Shape::Polygon) {
    for (long i = 0; i < nx; ++i)
      for (long k = 0; k < nz; ++k) pts.push_back({lo.x + (i + 0.5) * dp, lo.z + (k + 0.5) * dp});
    return pts;
  }
  // Even-odd rule as Region::contains applies it, with each lattice row's crossings of the outline found
  // once: a point is inside when an odd number of them lie to its right. Rows times edges instead of
  // points times edges, so an outline of 10^5 vertices fills in a fraction of a second.
  const std::vector<Point>& poly = r.polygon;
  std::vector<std::vector<double>> crossings(static_cast<std::size_t>(nz));
  for (long k = 0; k < nz; ++k) {
    const double z = lo.z + (k + 0.5) * dp;
    std::vector<double>& xs = crossings[static_cast<std::size_t>(k)];
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Point& a = poly[i];
      const Point& b = poly[j];
      if ((a.z > z) != (b.z > z)) xs.push_back((b.x - a.x) * (z - a.z) / (b.z - a.z) + a.x);
    }
    std::sort(xs.begin(), xs.end());
  }
  for (long i = 0; i < nx; ++i)
    for (long k = 0; k < nz; ++k) {
      const Point p{lo.x + (i + 0.5) * dp, lo.z + (k + 0.5) * dp};
      const std::vector<double>& xs = crossings[static_cast<std::size_t>(k)];
      if ((xs.end() - std::upper_bound(xs.begin(), xs.end(), p.x)) % 2 == 1) pts.push_back(p);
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
  if (w.motion.type == MotionSpec::Type::Piston && ps.layered())
    return static_cast<int>(std::max(1L, std::lround((w.region.max.z - w.region.min.z) / dp)));
  return 1;
}

int paddle_row(const WallSpec& w, double z, double dp) {
  return static_cast<int>(std::clamp(std::floor((z - w.region.min.z) / dp), 0.0, wall_bodies(w, dp) - 1.0));
}

// The half of a two-sided box wall a point is in, and its distance to the mid-plane parallel to that half's
// face. A wall is split across its thin direction: a point takes the nearer of the two long faces (which
// carry the water on either side), except within `reach` (the kernel's 2h) of an end face, where it takes
// that end's half, which acts on the water beyond the end on both sides of the wall. Without that, the water
// under a curtain wall's lip met only the half of the wall on its own side of the mid-plane: a wall pressure
// taken from the fluid (adami2012) then held it up too weakly, and it rose into the wall along the
// mid-plane (the chamber at dp = 0.25 m: 9 particles inside the front wall after 1 s, 21 after 5 s).
// adami2012 has no end halves (reach 0): there every particle acts on both sides, each with its side's pressure.
std::pair<std::uint16_t, double> wall_side(const Region& r, const Point& q, double reach) {
  const double d[4] = {q.x - r.min.x, r.max.x - q.x, q.z - r.min.z, r.max.z - q.z};
  const bool thin_in_x = r.max.x - r.min.x <= r.max.z - r.min.z;
  const int side = thin_in_x ? 0 : 2, end = thin_in_x ? 2 : 0;  // first of each pair of faces in d
  const int nearest_end = d[end] <= d[end + 1] ? end : end + 1;
  const int k = d[nearest_end] < reach ? nearest_end : d[side] <= d[side + 1] ? side : side + 1;
  const double half = k < 2 ? 0.5 * (r.max.x - r.min.x) : 0.5 * (r.max.z - r.min.z);
  return {static_cast<std::uint16_t>(kSideMinusX + k), std::max(0.0, half - d[k])};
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
  std::vector<std::pair<std::uint16_t, double>> wall_sides;
  std::uint16_t body = 0;
  const double end_reach = sc.physics.boundary == BoundaryKind::Dbc ? 2 * sc.physics.h : 0.0;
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
      wall_sides.push_back(w.two_sided ? wall_side(w.region, q, end_reach)
                                       : std::pair<std::uint16_t, double>{kAllSides, 0.0});
    }
  }
  // Fluid lattice points closer than 0.75 dp to a wall particle are inside the wall and dropped.
  // (hashed dp-wide bins: 9 look-ups per fluid point, which a tree map made the slowest part of a
  // ten-million-particle `sph check`)
  const double cell = dp;
  auto key = [&](long cx, long cz) { return static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ULL ^ static_cast<std::uint64_t>(cz); };
  auto cell_of = [&](double x, double z) { return std::make_pair(std::lround(std::floor(x / cell)), std::lround(std::floor(z / cell))); };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> bins;
  bins.reserve(walls.size());
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const auto [cx, cz] = cell_of(walls[i].x, walls[i].z);
    bins[key(cx, cz)].push_back(i);
  }
  // A coarse occupancy map (cells of 8 dp, each marked where some wall particle is within dp) lets the
  // bulk of the fluid, away from every wall, skip the nine bin look-ups.
  const double coarse = 8 * dp;
  double wx0 = INFINITY, wz0 = INFINITY, wx1 = -INFINITY, wz1 = -INFINITY;
  for (const Point& q : walls) {
    wx0 = std::min(wx0, q.x - dp); wz0 = std::min(wz0, q.z - dp);
    wx1 = std::max(wx1, q.x + dp); wz1 = std::max(wz1, q.z + dp);
  }
  const double ncx_d = walls.empty() ? 0 : std::floor((wx1 - wx0) / coarse) + 1, ncz_d = walls.empty() ? 0 : std::floor((wz1 - wz0) / coarse) + 1;
  const bool use_map = ncx_d * ncz_d > 0 && ncx_d * ncz_d <= 1e8;
  const long ncx = use_map ? static_cast<long>(ncx_d) : 0, ncz = use_map ? static_cast<long>(ncz_d) : 0;
  std::vector<std::uint8_t> occupied(static_cast<std::size_t>(ncx * ncz), 0);
  auto coarse_cell = [&](double v, double v0, long n) { return std::clamp(static_cast<long>(std::floor((v - v0) / coarse)), 0L, n - 1); };
  if (use_map)
    for (const Point& q : walls)
      for (long i = coarse_cell(q.x - dp, wx0, ncx); i <= coarse_cell(q.x + dp, wx0, ncx); ++i)
        for (long k = coarse_cell(q.z - dp, wz0, ncz); k <= coarse_cell(q.z + dp, wz0, ncz); ++k) occupied[static_cast<std::size_t>(i * ncz + k)] = 1;
  auto near_wall = [&](const Point& q) {
    if (walls.empty() || q.x < wx0 || q.x > wx1 || q.z < wz0 || q.z > wz1) return false;
    if (use_map && !occupied[static_cast<std::size_t>(coarse_cell(q.x, wx0, ncx) * ncz + coarse_cell(q.z, wz0, ncz))]) return false;
    const auto [cx, cz] = cell_of(q.x, q.z);
    for (long a = -1; a <= 1; ++a)
      for (long b = -1; b <= 1; ++b) {
        auto it = bins.find(key(cx + a, cz + b));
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
  // Column tops in a vector over the fluid's columns (-inf: no fluid there), then the highest top within
  // one kernel support of each column.
  auto column = [&](double x) { return std::lround(std::floor(x / dp)); };
  long c_lo = 0, c_hi = -1;
  for (const Point& q : fluid) {
    const long c = column(q.x);
    if (c_hi < c_lo) c_lo = c_hi = c;
    c_lo = std::min(c_lo, c);
    c_hi = std::max(c_hi, c);
  }
  const long reach = static_cast<long>(std::ceil(2 * sc.physics.h / dp)) + 1;
  std::vector<double> top(static_cast<std::size_t>(c_hi - c_lo + 1), -INFINITY);
  for (std::size_t i = 0; i < fluid.size(); ++i) {
    const double column_top = std::isnan(surface[i]) ? fluid[i].z : surface[i] - 0.5 * dp;
    double& t = top[static_cast<std::size_t>(column(fluid[i].x) - c_lo)];
    t = std::max(t, column_top);
  }
  std::vector<double> near_top(top.size(), -INFINITY);
  for (long c = 0; c < static_cast<long>(top.size()); ++c)
    for (long k = std::max(0L, c - reach); k <= std::min(static_cast<long>(top.size()) - 1, c + reach); ++k)
      near_top[static_cast<std::size_t>(c)] = std::max(near_top[static_cast<std::size_t>(c)], top[static_cast<std::size_t>(k)]);
  const TaitEOS& eos = sc.physics.eos;
  const double g = std::hypot(sc.physics.gx, sc.physics.gz);
  auto hydrostatic = [&](const Point& q) {
    // A particle takes the top of the highest fluid column within one kernel support, if any.
    const long c = column(q.x);
    double t = -INFINITY;
    if (c >= c_lo && c <= c_hi) {
      t = near_top[static_cast<std::size_t>(c - c_lo)];
    } else {  // a wall particle beside the fluid's columns
      for (long k = std::max(c - reach, c_lo); k <= std::min(c + reach, c_hi); ++k) t = std::max(t, top[static_cast<std::size_t>(k - c_lo)]);
    }
    if (!std::isfinite(t) || q.z > t) return eos.rho0;
    const double depth = t + 0.5 * dp - q.z;
    return static_cast<real>(eos.density(static_cast<real>(eos.rho0 * g * depth)));
  };
  for (const Point& q : fluid) p.push(q.x, q.z, m, hydrostatic(q), Kind::Fluid);
  for (std::size_t i = 0; i < walls.size(); ++i) {
    p.push(walls[i].x, walls[i].z, m, hydrostatic(walls[i]), wall_kind[i], wall_body[i], wall_index[i]);
    p.side.back() = wall_sides[i].first;
    p.side_offset.back() = static_cast<real>(wall_sides[i].second);
  }
  out.n_fluid = fluid.size();
  out.n_boundary = walls.size();
  return out;
}

}  // namespace sph
