#include "sph/core/particles.hpp"

#include <omp.h>

namespace sph {

void ParticleStore::resize(std::size_t n) {
  for_each_field([n](auto& v) { v.resize(n); });
}

void ParticleStore::push(pos_t px, pos_t pz, real m, real density, Kind k, std::uint16_t b, std::uint16_t w) {
  const auto i = size();
  resize(i + 1);
  x[i] = x0[i] = px;
  z[i] = z0[i] = pz;
  mass[i] = m;
  rho[i] = rho0[i] = density;
  kind[i] = k;
  body[i] = b;
  wall[i] = w;
  id[i] = static_cast<std::uint32_t>(i);
}

void ParticleStore::permute(const std::vector<std::uint32_t>& order) {
  const std::size_t n = order.size();
  for_each_field([&](auto& v) {
    auto& out = std::get<std::remove_reference_t<decltype(v)>>(spare_);
    out.resize(n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) out[i] = v[order[i]];
    v.swap(out);
  });
}

void ParticleStore::permute(const std::vector<std::uint32_t>& order, std::size_t before, std::size_t after) {
  const std::size_t n = order.size();
  for_each_field([&](auto& v) {
    auto& out = std::get<std::remove_reference_t<decltype(v)>>(spare_);
    out.resize(before + n + after);
    auto* o = out.data() + before;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) o[i] = v[order[i]];
    v.swap(out);
  });
}

}  // namespace sph
