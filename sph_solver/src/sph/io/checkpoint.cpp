#include "sph/io/checkpoint.hpp"

#include <cstring>
#include <type_traits>

namespace sph {

namespace {
// Fields are stored as field_00, field_01, ... in ParticleStore::for_each_field order; Kind goes as uint8.
template <class V>
void save_field(H5Group& g, const std::string& name, const V& v) {
  using T = typename V::value_type;
  if constexpr (std::is_same_v<T, Kind>) {
    std::vector<std::uint8_t> k(v.size());
    std::memcpy(k.data(), v.data(), v.size());
    g.write(name, k);
  } else {
    g.write(name, v);
  }
}

template <class V>
void load_field(const H5Group& g, const std::string& name, V& v) {
  using T = typename V::value_type;
  if constexpr (std::is_same_v<T, Kind>) {
    const auto k = g.read<std::uint8_t>(name);
    v.resize(k.size());
    std::memcpy(v.data(), k.data(), k.size());
  } else {
    v = g.read<T>(name);
  }
}

std::string field_name(int k) { return "field_" + std::to_string(100 + k).substr(1); }
}  // namespace

void save_particles(H5Group& g, ParticleStore& p) {
  int k = 0;
  p.for_each_field([&](auto& v) { save_field(g, field_name(k++), v); });
  g.attr("n_fields", static_cast<double>(k));
}

ParticleStore load_particles(const H5Group& g) {
  ParticleStore p;
  int k = 0;
  p.for_each_field([&](auto& v) { load_field(g, field_name(k++), v); });
  if (static_cast<int>(g.attr_double("n_fields")) != k)
    throw IoError("checkpoint: particle field count differs from this build's (written by another version)");
  return p;
}

}  // namespace sph
