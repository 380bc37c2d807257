#include "sph/io/outputs.hpp"

#include <cstdio>
#include <fstream>

#include "sph/io/hdf5_file.hpp"

namespace sph {

void commit_file(const fs::path& tmp, const fs::path& final_path) { fs::rename(tmp, final_path); }

SnapshotWriter::SnapshotWriter(fs::path out_dir, bool writes_files) : dir_(std::move(out_dir)), files_(writes_files) {}

void SnapshotWriter::restore(const std::vector<double>& times, const std::vector<std::size_t>& sizes) {
  times_ = times;
  sizes_ = sizes;
  entries_.clear();
  char name[64];
  for (std::size_t k = 0; k < times.size(); ++k) {
    std::snprintf(name, sizeof name, "snap_%05zu.h5", k);
    entries_.push_back(name);
  }
}

void SnapshotWriter::write(const State& s) { write(s.p, s.physics.eos, s.t); }

void SnapshotWriter::write(const ParticleStore& p, const TaitEOS& eos, double t) {
  char name[64];
  std::snprintf(name, sizeof name, "snap_%05zu.h5", entries_.size());
  const std::size_t n = p.size();
  if (!files_) {
    entries_.push_back(name);
    times_.push_back(t);
    sizes_.push_back(n);
    return;
  }
  const fs::path pdir = dir_ / "particles";
  fs::create_directories(pdir);
  const fs::path final_path = pdir / name, tmp = pdir / (std::string(name) + ".tmp");
  std::vector<float> x(n), y(n, 0.f), z(n), pr(n);
  std::vector<std::uint8_t> kind(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<float>(p.x[i]);
    z[i] = static_cast<float>(p.z[i]);
    pr[i] = eos.pressure(p.rho[i]);
    kind[i] = static_cast<std::uint8_t>(p.kind[i]);
  }
  {
    H5File f = H5File::create(tmp.string());
    f.attr("time", t);
    f.write("x", x); f.write("y", y); f.write("z", z);
    f.write("vx", p.vx); f.write("vz", p.vz);
    f.write("rho", p.rho); f.write("pressure", pr);
    f.write("kind", kind); f.write("id", p.id);
  }
  commit_file(tmp, final_path);
  entries_.push_back(name);
  times_.push_back(t);
  sizes_.push_back(n);
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  const fs::path final_path = dir_ / "particles.xdmf", tmp = dir_ / "particles.xdmf.tmp";
  {
    std::ofstream o(tmp);
    o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
         "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < entries_.size(); ++k) {
      const std::string f = "particles/" + entries_[k];
      const std::size_t n = sizes_[k];
      auto item = [&](const std::string& ds, const char* type, int prec) {
        o << "     <DataItem Dimensions=\"" << n << "\" NumberType=\"" << type << "\" Precision=\"" << prec
          << "\" Format=\"HDF\">" << f << ":/" << ds << "</DataItem>\n";
      };
      o << "   <Grid Name=\"step" << k << "\" GridType=\"Uniform\">\n    <Time Value=\"" << times_[k] << "\"/>\n"
        << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
        << "    <Geometry GeometryType=\"X_Y_Z\">\n";
      item("x", "Float", 4); item("y", "Float", 4); item("z", "Float", 4);
      o << "    </Geometry>\n";
      const std::pair<const char*, const char*> fields[] = {{"vx", "Float"}, {"vz", "Float"}, {"rho", "Float"},
                                                            {"pressure", "Float"}, {"kind", "UChar"}, {"id", "UInt"}};
      for (const auto& [ds, type] : fields) {
        o << "    <Attribute Name=\"" << ds << "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
        item(ds, type, std::string(type) == "UChar" ? 1 : 4);
        o << "    </Attribute>\n";
      }
      o << "   </Grid>\n";
    }
    o << "  </Grid>\n </Domain>\n</Xdmf>\n";
  }
  commit_file(tmp, final_path);
}

void write_gauges(const fs::path& path, const std::vector<GaugeSeries>& series) {
  fs::path tmp = path;
  tmp += ".tmp";
  {
    H5File f = H5File::create(tmp.string());
    for (const auto& g : series) {
      H5Group grp = f.group(g.spec.name);
      grp.write("t", g.t);
      grp.write("value", g.value);
      const char* kind = "pressure";
      const char* units = "Pa";
      switch (g.spec.kind) {
        case GaugeSpec::Kind::Pressure: break;
        case GaugeSpec::Kind::Velocity: kind = "velocity"; units = "m/s"; grp.write("value_z", g.value_z); break;
        case GaugeSpec::Kind::Elevation: kind = "elevation"; units = "m (free-surface z)"; break;
        case GaugeSpec::Kind::SurgeFront: kind = "surge_front"; units = "m (from origin)"; break;
        case GaugeSpec::Kind::Force: kind = "force"; units = "N/m (x; value_z: z)"; grp.write("value_z", g.value_z); break;
        case GaugeSpec::Kind::Overtopping:
          kind = "overtopping";
          units = "m^3/m (water at rest density that crossed the line over the wall since t = 0, +x positive)";
          break;
        case GaugeSpec::Kind::Paddle:
          kind = "paddle";
          units = "m (displacement, of a layered paddle its displaced water over the depth; velocity m/s, "
                  "correction and drift m/s, eta_gauge m; layer_force N/m and layer_velocity m/s: a row per sample, "
                  "a column per body, of a layered paddle per particle row from the bottom up)";
          grp.write("velocity", g.velocity);
          grp.write("correction", g.correction);
          grp.write("drift", g.drift);
          grp.write("eta_gauge", g.eta_gauge);
          grp.write("layer_force", g.layer_force, g.layer_bodies.size());
          grp.write("layer_velocity", g.layer_velocity, g.layer_bodies.size());
          break;
      }
      grp.attr("kind", std::string(kind));
      grp.attr("units", std::string(units));
      if (g.spec.kind == GaugeSpec::Kind::SurgeFront) grp.attr("origin", g.spec.origin);
      else if (g.spec.kind == GaugeSpec::Kind::Force) {
        grp.attr("wall", std::to_string(g.spec.wall));
      } else grp.attr("position", std::vector<double>{g.spec.position.x, g.spec.position.z});  // overtopping: the crest
      if (g.spec.kind == GaugeSpec::Kind::Elevation) grp.attr("still_water_level", g.spec.still_water_level);
    }
  }
  commit_file(tmp, path);
}

void write_json(const fs::path& path, const nlohmann::json& j) {
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream o(tmp);
    o << j.dump(2) << "\n";
  }
  commit_file(tmp, path);
}

}  // namespace sph
