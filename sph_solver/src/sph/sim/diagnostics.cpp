#include "sph/sim/diagnostics.hpp"

#include <algorithm>
#include <cmath>

#include "sph/io/hdf5_file.hpp"
#include "sph/io/outputs.hpp"

namespace sph {

void DiagnosticsSeries::sample(const State& s, Communicator& comm, double dt) {
  const ParticleStore& p = s.p;
  const TaitEOS& eos = s.physics.eos;
  const double gx = s.physics.gx, gz = s.physics.gz;
  const std::size_t b = s.owned_begin(), n = s.owned_end();
  if (!datum_set) {
    double low = INFINITY;
    for (std::size_t i = b; i < n; ++i)
      if (p.kind[i] == Kind::Fluid) low = std::min(low, static_cast<double>(p.z[i]));
    datum_z = -comm.max(-low);
    datum_set = true;
  }
  double sums[4] = {0, 0, 0, 0};  // kinetic, potential, elastic, fluid count
  double peaks[2] = {0, 0};       // density deviation, speed
  for (std::size_t i = b; i < n; ++i) {
    if (p.kind[i] != Kind::Fluid) continue;
    const double m = p.mass[i], vx = p.vx[i], vz = p.vz[i], rho = p.rho[i];
    const double v2 = vx * vx + vz * vz;
    sums[0] += 0.5 * m * v2;
    sums[1] -= m * (gx * p.x[i] + gz * (p.z[i] - datum_z));
    sums[2] += m * eos.specific_energy(rho);
    sums[3] += 1;
    peaks[0] = std::max(peaks[0], std::abs(rho / eos.rho0 - 1));
    peaks[1] = std::max(peaks[1], v2);
  }
  comm.sum(sums, 4);
  comm.max(peaks, 2);
  t.push_back(s.t);
  this->dt.push_back(dt);
  kinetic.push_back(sums[0]);
  potential.push_back(sums[1]);
  elastic.push_back(sums[2]);
  fluid_particles.push_back(sums[3]);
  max_density_deviation.push_back(peaks[0]);
  max_speed.push_back(std::sqrt(peaks[1]));
}

void DiagnosticsSeries::save(H5Group& g) const {
  g.write("t", t);
  g.write("dt", dt);
  g.write("max_density_deviation", max_density_deviation);
  g.write("max_speed", max_speed);
  g.write("kinetic_energy", kinetic);
  g.write("potential_energy", potential);
  g.write("elastic_energy", elastic);
  g.write("fluid_particles", fluid_particles);
  g.attr("potential_datum_z", datum_z);
}

void DiagnosticsSeries::load(const H5Group& g) {
  t = g.read<double>("t");
  dt = g.read<double>("dt");
  max_density_deviation = g.read<double>("max_density_deviation");
  max_speed = g.read<double>("max_speed");
  kinetic = g.read<double>("kinetic_energy");
  potential = g.read<double>("potential_energy");
  elastic = g.read<double>("elastic_energy");
  fluid_particles = g.read<double>("fluid_particles");
  datum_z = g.attr_double("potential_datum_z");
  datum_set = true;
}

void DiagnosticsSeries::write(const std::filesystem::path& path) const {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    H5File f = H5File::create(tmp.string());
    save(f);
    f.attr("units", std::string("t s, dt s, max_density_deviation |rho/rho0 - 1|, max_speed m/s, energies J/m "
                                "(per unit width; potential above potential_datum_z), fluid_particles count"));
  }
  commit_file(tmp, path);
}

}  // namespace sph
