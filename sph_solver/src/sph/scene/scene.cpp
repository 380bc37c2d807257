#include "sph/scene/scene.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "sph/io/hdf5_file.hpp"

namespace sph {

namespace {

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

std::string render(const toml::node& n) {
  std::ostringstream s;
  n.visit([&](auto&& v) { s << v; });
  return s.str();
}

// Reads one table, remembering which keys were read, so that anything left over is an unknown key.
class Section {
 public:
  Section(const toml::table* t, std::string path, std::string source)
      : t_(t), path_(std::move(path)), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw SceneError(source_ + ": " + qualified(key) + ": " + what);
  }
  std::string qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) { known_.insert(key); return t_ && t_->contains(key); }
  const toml::node* node(const std::string& key) { known_.insert(key); return t_ ? t_->get(key) : nullptr; }

  double number(const std::string& key, double def, const std::string& unit, double lo = -INFINITY,
                double hi = INFINITY, bool lo_open = false) {
    const toml::node* n = node(key);
    if (!n) return def;
    return as_number(key, *n, unit, lo, hi, lo_open);
  }
  double required_number(const std::string& key, const std::string& unit, double lo = -INFINITY,
                         double hi = INFINITY, bool lo_open = false) {
    if (!has(key)) fail(key, "missing; expected a number in " + unit);
    return number(key, 0, unit, lo, hi, lo_open);
  }
  double as_number(const std::string& key, const toml::node& n, const std::string& unit, double lo, double hi,
                   bool lo_open) const {
    double v;
    if (auto f = n.value_exact<double>()) v = *f;
    else if (auto i = n.value_exact<int64_t>()) v = static_cast<double>(*i);
    else fail(key, "expected a number in " + unit + ", got " + type_name(n) + " (" + render(n) +
                       "); write plain SI numbers without units");
    if (!std::isfinite(v)) fail(key, "must be finite, got " + render(n));
    if (lo_open ? !(v > lo) : !(v >= lo))
      fail(key, render(n) + " is too small; valid: " + (lo_open ? "> " : ">= ") + fmt(lo) + " " + unit);
    if (!(v <= hi)) fail(key, render(n) + " is too large; valid: <= " + fmt(hi) + " " + unit);
    return v;
  }
  int integer(const std::string& key, int def, int lo, int hi) {
    const toml::node* n = node(key);
    if (!n) return def;
    auto i = n->value_exact<int64_t>();
    if (!i) fail(key, "expected an integer, got " + type_name(*n) + " (" + render(*n) + ")");
    if (*i < lo || *i > hi) fail(key, std::to_string(*i) + " is out of range; valid: " + std::to_string(lo) + " to " + std::to_string(hi));
    return static_cast<int>(*i);
  }
  bool boolean(const std::string& key, bool def) {
    const toml::node* n = node(key);
    if (!n) return def;
    auto b = n->value_exact<bool>();
    if (!b) fail(key, "expected true or false, got " + type_name(*n) + " (" + render(*n) + ")");
    return *b;
  }
  std::string string(const std::string& key, const std::string& def) {
    const toml::node* n = node(key);
    if (!n) return def;
    auto s = n->value_exact<std::string>();
    if (!s) fail(key, "expected a string, got " + type_name(*n) + " (" + render(*n) + ")");
    return *s;
  }
  std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& valid) {
    const std::string s = string(key, def);
    if (std::find(valid.begin(), valid.end(), s) == valid.end()) fail(key, "\"" + s + "\" is not valid; valid: " + join(valid));
    return s;
  }
  Point point(const std::string& key, const std::string& unit) {
    const toml::node* n = node(key);
    if (!n) fail(key, "missing; expected [x, z] in " + unit);
    return as_point(key, *n, unit);
  }
  Point as_point(const std::string& key, const toml::node& n, const std::string& unit) const {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 2) fail(key, "expected [x, z] (two numbers in " + unit + "), got " + render(n));
    return {as_number(key, *a->get(0), unit, -INFINITY, INFINITY, false),
            as_number(key, *a->get(1), unit, -INFINITY, INFINITY, false)};
  }
  Section table(const std::string& key) {
    const toml::node* n = node(key);
    if (n && !n->is_table()) fail(key, "expected a table, got " + type_name(*n));
    return Section(n ? n->as_table() : nullptr, qualified(key), source_);
  }
  // Every key present but never read is an error, with the valid names.
  void finish() const {
    if (!t_) return;
    for (auto&& [k, v] : *t_) {
      const std::string key(k.str());
      if (!known_.count(key)) {
        std::vector<std::string> valid(known_.begin(), known_.end());
        fail(key, "unknown key; valid keys here: " + join(valid));
      }
    }
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }
  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

 private:
  const toml::table* t_;
  std::string path_, source_;
  std::set<std::string> known_;
};

// Applies "a.b.c=value" to the table; the value is parsed as TOML (numbers, strings, arrays, booleans).
void apply_override(toml::table& root, const std::string& text, const std::string& source) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(source + ": --set " + text + ": expected section.key=value");
  const std::string path = text.substr(0, eq);
  std::string value = text.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    try {  // a bare word is taken as a string: --set physics.kernel=wendland_c2
      parsed = toml::parse("v = \"" + value + "\"");
    } catch (const toml::parse_error& e) {
      throw SceneError(source + ": --set " + text + ": value is not a TOML value: " + std::string(e.description()));
    }
  }
  toml::table* t = &root;
  std::string rest = path;
  for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
    std::string part = rest.substr(0, dot);
    rest = rest.substr(dot + 1);
    // "wall[1]" addresses the second [[wall]] table.
    long index = -1;
    if (const auto br = part.find('['); br != std::string::npos && part.back() == ']') {
      try {
        index = std::stol(part.substr(br + 1, part.size() - br - 2));
      } catch (const std::exception&) {
        index = -2;
      }
      part = part.substr(0, br);
    }
    toml::node* n = t->get(part);
    if (index != -1) {
      toml::array* a = n ? n->as_array() : nullptr;
      if (!a || index < 0 || static_cast<std::size_t>(index) >= a->size() || !a->get(index)->is_table())
        throw SceneError(source + ": --set " + text + ": '" + part + "' has no table at index " + std::to_string(index));
      n = a->get(index);
    }
    if (!n) { t->insert(part, toml::table{}); n = t->get(part); }
    if (!n->is_table()) throw SceneError(source + ": --set " + text + ": '" + part + "' is not a section");
    t = n->as_table();
  }
  t->insert_or_assign(rest, *parsed.get("v"));
}

Region read_region(Section& s, bool allow_tank) {
  Region r;
  const bool has_box = s.has("min") || s.has("max");
  const bool has_poly = s.has("polygon");
  std::string shape = s.choice("shape", has_poly ? "polygon" : "box",
                               allow_tank ? std::vector<std::string>{"box", "polygon", "tank"}
                                          : std::vector<std::string>{"box", "polygon"});
  if (shape == "polygon") {
    r.shape = Region::Shape::Polygon;
    const toml::node* n = s.node("polygon");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() < 3) s.fail("polygon", "expected at least three [x, z] vertices");
    for (const auto& v : *a) r.polygon.push_back(s.as_point("polygon", v, "m"));
    double area = 0;
    for (std::size_t i = 0; i < r.polygon.size(); ++i) {
      const Point& p = r.polygon[i];
      const Point& q = r.polygon[(i + 1) % r.polygon.size()];
      area += p.x * q.z - q.x * p.z;
    }
    if (std::abs(area) < 1e-12) s.fail("polygon", "encloses no area (vertices collinear or repeated)");
    // A simple polygon: no two non-adjacent edges cross.
    const std::size_t n_v = r.polygon.size();
    auto cross = [](Point a, Point b, Point c) { return (b.x - a.x) * (c.z - a.z) - (b.z - a.z) * (c.x - a.x); };
    for (std::size_t i = 0; i < n_v; ++i)
      for (std::size_t j = i + 2; j < n_v; ++j) {
        if (i == 0 && j == n_v - 1) continue;
        const Point a = r.polygon[i], b = r.polygon[(i + 1) % n_v], c = r.polygon[j], d = r.polygon[(j + 1) % n_v];
        if (cross(a, b, c) * cross(a, b, d) < 0 && cross(c, d, a) * cross(c, d, b) < 0)
          s.fail("polygon", "edges " + std::to_string(i) + " and " + std::to_string(j) + " cross; the outline must not intersect itself");
      }
  } else {
    r.shape = shape == "tank" ? Region::Shape::Tank : Region::Shape::Box;
    if (!has_box) s.fail("min", "missing; a " + shape + " needs min = [x, z] and max = [x, z]");
    r.min = s.point("min", "m");
    r.max = s.point("max", "m");
    if (!(r.max.x > r.min.x) || !(r.max.z > r.min.z)) s.fail("max", "must exceed min in both x and z (zero or negative size)");
  }
  return r;
}

}  // namespace

bool Region::contains(double x, double z) const {
  if (shape != Shape::Polygon) return x >= min.x && x <= max.x && z >= min.z && z <= max.z;
  bool in = false;  // even-odd rule
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Point& a = polygon[i];
    const Point& b = polygon[j];
    if ((a.z > z) != (b.z > z) && x < (b.x - a.x) * (z - a.z) / (b.z - a.z) + a.x) in = !in;
  }
  return in;
}

// A paddle driven by the far field: the coupling file, its mode, and the checks that the file fits the
// scene (depth, section position); the time span is checked once time.end is known.
void read_coupled_paddle(Section& m, PistonSpec& ps, const std::string& source) {
  const std::string file = m.string("coupling_file", "");
  if (file.empty()) m.fail("coupling_file", "missing; theory = \"coupled\" needs the far field's coupling.h5");
  std::filesystem::path fp(file);
  if (fp.is_relative()) fp = std::filesystem::path(source).parent_path() / fp;
  if (!std::filesystem::exists(fp)) m.fail("coupling_file", "cannot open " + fp.string());
  try {
    ps.coupling = CouplingInflow::load(fp.string());
  } catch (const IoError& e) {
    m.fail("coupling_file", e.what());
  }
  const CouplingMeta& meta = ps.coupling->meta();
  ps.coupling_mode = m.choice("coupling_mode", "flux_piston", {"flux_piston", "profile"}) == "profile"
                         ? PistonSpec::CouplingMode::Profile
                         : PistonSpec::CouplingMode::FluxPiston;
  ps.transfer_correction = m.boolean("transfer_correction", true);
  if (std::abs(meta.depth - ps.depth) > 1e-6 * ps.depth)
    m.fail("depth", Section::fmt(ps.depth) + " m differs from the coupling file's depth " + Section::fmt(meta.depth) +
                        " m (" + fp.string() + "); the far field and the near field must share the still-water depth");
  if (m.has("coupling_x")) {
    const double x = m.number("coupling_x", 0, "m (far-field x of the paddle face at rest)");
    const double tol = 0.5 * meta.cell_length + 1e-9;
    if (std::abs(x - meta.x_c) > tol && std::abs(x - meta.x_c_requested) > tol)
      m.fail("coupling_x", Section::fmt(x) + " m is not the coupling file's section x_c = " + Section::fmt(meta.x_c) +
                               " m (requested " + Section::fmt(meta.x_c_requested) + " m, cells " +
                               Section::fmt(meta.cell_length) + " m long)");
  }
  ps.height = meta.wave_height;
  ps.period = meta.wave_period;
  const std::string ab = m.choice("absorption", "long_wave", {"none", "long_wave", "linear"});
  ps.absorption = ab == "none" ? PistonSpec::Absorption::None : ab == "linear" ? PistonSpec::Absorption::Linear : PistonSpec::Absorption::LongWave;
}

Scene parse_scene(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": not valid TOML: " << e.description();
    throw SceneError(s.str());
  }
  for (const auto& o : overrides) apply_override(root, o, source);

  Scene sc;
  sc.source = source;
  Section top(&root, "", source);

  Section meta = top.table("scene");
  sc.name = meta.string("name", "scene");
  sc.type = meta.choice("type", "sph", {"sph"});
  sc.description = meta.string("description", "");
  meta.finish();

  Section dom = top.table("domain");
  sc.domain_min = dom.point("min", "m");
  sc.domain_max = dom.point("max", "m");
  if (!(sc.domain_max.x > sc.domain_min.x) || !(sc.domain_max.z > sc.domain_min.z))
    dom.fail("max", "must exceed domain.min in both x and z");
  dom.finish();

  Section res = top.table("resolution");
  sc.dp = res.required_number("dp", "m", 0, INFINITY, true);
  sc.h_factor = res.number("h_factor", 1.3, "(h/dp)", 0.5, 3.0);
  res.finish();

  Section ph = top.table("physics");
  PhysicsOptions& po = sc.physics;
  const std::string kernel = ph.choice("kernel", "quadratic", {"quadratic", "wendland_c2", "cubic_spline"});
  po.kernel = kernel == "wendland_c2" ? KernelKind::WendlandC2 : kernel == "cubic_spline" ? KernelKind::CubicSpline : KernelKind::Quadratic;
  const std::string visc = ph.choice("viscosity", "artificial", {"artificial", "laminar", "laminar_sps"});
  po.viscosity = visc == "laminar" ? ViscosityKind::Laminar : visc == "laminar_sps" ? ViscosityKind::LaminarSps : ViscosityKind::Artificial;
  po.alpha = static_cast<real>(ph.number("alpha", 0.01, "(-)", 0, 10));
  po.nu = static_cast<real>(ph.number("nu", 1e-6, "m^2/s", 0, 10));
  po.sps_cs = static_cast<real>(ph.number("sps_cs", 0.12, "(-)", 0, 1));
  po.sps_ci = static_cast<real>(ph.number("sps_ci", 0.0066, "(-)", 0, 1));
  const std::string diff = ph.choice("density_diffusion", "none", {"none", "molteni2009", "fourtakas2019"});
  po.diffusion = diff == "molteni2009" ? DiffusionKind::Molteni2009 : diff == "fourtakas2019" ? DiffusionKind::Fourtakas2019 : DiffusionKind::None;
  po.delta = static_cast<real>(ph.number("delta", 0.1, "(-)", 0, 1));
  po.xsph_eps = static_cast<real>(ph.number("xsph", 0.0, "(-)", 0, 1));
  sc.shepard_every = ph.integer("shepard_every", 0, 0, 1000000);
  const double rho0 = ph.number("rho0", 1000, "kg/m^3", 0, INFINITY, true);
  const double gamma = ph.number("gamma", 7, "(-)", 1, 20);
  const Point g = ph.has("gravity") ? ph.point("gravity", "m/s^2") : Point{0, -9.81};
  po.gx = static_cast<real>(g.x);
  po.gz = static_cast<real>(g.z);
  const bool has_c0 = ph.has("c0");
  const double c0_given = ph.number("c0", 0, "m/s", 0, INFINITY, true);
  sc.c0_coef = ph.number("c0_coef", 20, "(-)", 0, INFINITY, true);
  sc.reference_depth = ph.number("reference_depth", 0, "m", 0, INFINITY);
  sc.expected_speed = ph.number("expected_speed", 0, "m/s", 0, INFINITY);
  const Point band = ph.has("density_band") ? ph.point("density_band", "kg/m^3") : Point{0.7 * rho0, 1.3 * rho0};
  sc.rho_min = band.x;
  sc.rho_max = band.z;
  if (!(sc.rho_min < rho0 && rho0 < sc.rho_max)) ph.fail("density_band", "must bracket rho0 = " + Section::fmt(rho0));
  ph.finish();

  Section tm = top.table("time");
  sc.t_end = tm.required_number("end", "s", 0, INFINITY, true);
  sc.cfl = tm.number("cfl", 0.2, "(-)", 0, 1, true);
  sc.dt_floor_ratio = tm.number("dt_floor_ratio", 1e-3, "(-)", 0, 1);
  const std::string integ = tm.choice("integrator", "symplectic", {"verlet", "symplectic", "predictor_corrector"});
  sc.integrator = integ == "verlet" ? IntegratorKind::Verlet : integ == "predictor_corrector" ? IntegratorKind::PredictorCorrector : IntegratorKind::Symplectic;
  sc.verlet_euler_every = tm.integer("verlet_euler_every", 40, 1, 1000000);
  tm.finish();

  Section out = top.table("output");
  sc.gauge_interval = out.number("gauge_interval", 0.01, "s", 0, INFINITY);
  sc.diagnostics_interval = out.number("diagnostics_interval", sc.t_end / 500, "s", 0, INFINITY, true);
  sc.snapshot_interval = out.number("snapshot_interval", 0, "s", 0, INFINITY);
  sc.checkpoint_interval = out.number("checkpoint_interval", 0, "s", 0, INFINITY);
  sc.checkpoint_wall_interval = out.number("checkpoint_wall_interval", 600, "s", 0, INFINITY);
  sc.write_final_snapshot = out.boolean("final_snapshot", true);
  out.finish();

  auto each_table = [&](const std::string& key, auto&& f) {
    const toml::node* n = top.node(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) top.fail(key, "expected an array of tables ([[" + key + "]])");
    for (std::size_t i = 0; i < a->size(); ++i) {
      Section s(a->get(i)->as_table(), key + "[" + std::to_string(i) + "]", source);
      f(s);
      s.finish();
    }
  };
  each_table("fluid", [&](Section& s) {
    Region r = read_region(s, false);
    // Under a structure (the chamber's front wall) a column's top is the structure's underside, not the sea
    // surface: such a region names the surface its hydrostatic start is measured from.
    r.surface = s.number("surface", NAN, "m (z of the free surface for the initial hydrostatic pressure)");
    r.jitter = s.number("jitter", 0, "(fraction of dp, a disordered start)", 0, 0.5);
    sc.fluid.push_back(std::move(r));
  });
  each_table("wall", [&](Section& s) {
    WallSpec w;
    w.name = s.string("name", "wall" + std::to_string(sc.walls.size()));
    w.region = read_region(s, true);
    w.layers = s.integer("layers", 3, 1, 20);
    Section m = s.table("motion");
    const std::string mt = m.choice("type", "none", {"none", "sinusoidal", "piston"});
    if (mt == "piston") {
      w.motion.type = MotionSpec::Type::Piston;
      PistonSpec& ps = w.motion.piston;
      const std::string theory = m.choice("theory", "biesel", {"biesel", "madsen", "series", "coupled"});
      ps.theory = theory == "madsen"    ? PistonSpec::Theory::Madsen
                  : theory == "series"  ? PistonSpec::Theory::Series
                  : theory == "coupled" ? PistonSpec::Theory::Coupled
                                        : PistonSpec::Theory::Biesel;
      ps.depth = m.required_number("depth", "m", 0, INFINITY, true);
      ps.still_water_level = m.number("still_water_level", ps.depth, "m (z of the still-water surface)");
      if (ps.theory == PistonSpec::Theory::Coupled) {
        read_coupled_paddle(m, ps, source);
      } else if (ps.theory == PistonSpec::Theory::Series) {
        const std::string file = m.string("series_file", "");
        if (file.empty()) m.fail("series_file", "missing; theory = \"series\" needs a CSV file of t and position (or velocity)");
        ps.series_is_velocity = m.choice("series_kind", "position", {"position", "velocity"}) == "velocity";
        std::filesystem::path fp(file);
        if (fp.is_relative()) fp = std::filesystem::path(source).parent_path() / fp;
        std::ifstream in(fp);
        if (!in) m.fail("series_file", "cannot open " + fp.string());
        std::string line;
        int row = 0;
        while (std::getline(in, line)) {
          ++row;
          if (line.empty() || line[0] == '#' || !(std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-' || line[0] == '.')) continue;
          std::replace(line.begin(), line.end(), ',', ' ');
          std::istringstream ls(line);
          double t, v;
          if (!(ls >> t >> v) || !std::isfinite(t) || !std::isfinite(v))
            m.fail("series_file", fp.string() + ":" + std::to_string(row) + ": expected two numbers (t, value)");
          if (!ps.series_t.empty() && t <= ps.series_t.back())
            m.fail("series_file", fp.string() + ":" + std::to_string(row) + ": times must increase");
          ps.series_t.push_back(t);
          ps.series_v.push_back(v);
        }
        if (ps.series_t.size() < 2) m.fail("series_file", fp.string() + ": needs at least two rows");
        ps.period = m.number("period", 0, "s (for the drift-correction time scale)", 0, INFINITY);
        ps.absorption = PistonSpec::Absorption::None;
        if (m.has("absorption") && m.string("absorption", "none") != "none")
          m.fail("absorption", "active absorption needs a target wave; with theory = \"series\" use \"none\"");
      } else {
        ps.height = m.required_number("height", "m", 0, INFINITY, true);
        ps.period = m.required_number("period", "s", 0, INFINITY, true);
        const std::string ab = m.choice("absorption", "long_wave", {"none", "long_wave", "linear"});
        ps.absorption = ab == "none" ? PistonSpec::Absorption::None : ab == "linear" ? PistonSpec::Absorption::Linear : PistonSpec::Absorption::LongWave;
      }
      ps.phase = m.number("phase", 0, "rad");
      // The far field is already ramped: a coupled paddle follows it from rest unless asked otherwise.
      ps.ramp_periods = m.number("ramp_periods", ps.theory == PistonSpec::Theory::Coupled ? 0 : 2, "periods", 0, 1000);
      ps.gauge_distance = m.number("gauge_distance", -1, "m", 0, INFINITY);  // default set below from h
      ps.drift_fraction = m.number("drift_fraction", 0.05, "(of the stroke)", 0, 10, true);
      ps.drift_periods = m.number("drift_periods", 3, "periods", 0, 1e6, true);
      ps.max_acceleration = m.number("max_acceleration", 0, "m/s^2", 0, INFINITY);
    } else if (mt == "sinusoidal") {
      w.motion.type = MotionSpec::Type::Sinusoidal;
      w.motion.amplitude = m.required_number("amplitude", "m", 0, INFINITY);
      w.motion.period = m.required_number("period", "s", 0, INFINITY, true);
      w.motion.phase = m.number("phase", 0, "rad");
      w.motion.ramp = m.number("ramp", 0, "s", 0, INFINITY);
      if (m.has("direction")) w.motion.direction = m.point("direction", "(-)");
      const double len = std::hypot(w.motion.direction.x, w.motion.direction.z);
      if (!(len > 0)) m.fail("direction", "must be a non-zero vector");
      w.motion.direction = {w.motion.direction.x / len, w.motion.direction.z / len};
    }
    m.finish();
    sc.walls.push_back(w);
  });
  each_table("gauge", [&](Section& s) {
    GaugeSpec gs;
    gs.name = s.string("name", "");
    if (gs.name.empty()) s.fail("name", "missing; every gauge needs a name (its group in gauges.h5)");
    for (const auto& other : sc.gauges)
      if (other.name == gs.name) s.fail("name", "\"" + gs.name + "\" is used by another gauge");
    const std::string kind = s.choice("kind", "pressure", {"pressure", "velocity", "elevation", "surge_front", "force"});
    if (kind == "force") {
      gs.kind = GaugeSpec::Kind::Force;
      const std::string wall = s.string("wall", "");
      for (std::size_t i = 0; i < sc.walls.size(); ++i)
        if (sc.walls[i].name == wall) gs.wall = static_cast<int>(i + 1);
      if (!gs.wall) {
        std::vector<std::string> names;
        for (const auto& w : sc.walls) names.push_back(w.name);
        s.fail("wall", "\"" + wall + "\" is not a wall of this scene; walls: " + Section::join(names));
      }
      if (s.has("min")) gs.seg_min = s.point("min", "m");
      if (s.has("max")) gs.seg_max = s.point("max", "m");
    } else if (kind == "surge_front") {
      gs.kind = GaugeSpec::Kind::SurgeFront;
      gs.origin = s.number("origin", 0, "m");
    } else if (kind == "elevation") {
      gs.kind = GaugeSpec::Kind::Elevation;
      gs.position = {s.required_number("x", "m"), 0};
      gs.still_water_level = s.number("still_water_level", 0, "m (z subtracted from the surface level)");
    } else {
      gs.kind = kind == "velocity" ? GaugeSpec::Kind::Velocity : GaugeSpec::Kind::Pressure;
      gs.position = s.point("position", "m");
    }
    sc.gauges.push_back(gs);
  });
  each_table("damping", [&](Section& s) {
    DampingSpec d;
    d.x_start = s.required_number("x_start", "m");
    d.x_end = s.required_number("x_end", "m");
    if (d.x_end == d.x_start) s.fail("x_end", "must differ from x_start (the zone has no length)");
    d.strength = s.number("strength", 0, "1/s", 0, INFINITY);
    if (d.strength <= 0) s.fail("strength", "missing or zero; the relaxation rate at the zone's end, 1/s (e.g. 10/T)");
    sc.damping.push_back(d);
  });
  top.finish();

  // Cross-checks that need several sections.
  if (sc.fluid.empty()) throw SceneError(source + ": fluid: no [[fluid]] region; a scene needs at least one");
  auto inside_domain = [&](double x, double z) {
    return x >= sc.domain_min.x && x <= sc.domain_max.x && z >= sc.domain_min.z && z <= sc.domain_max.z;
  };
  double top_z = -INFINITY, bottom_z = INFINITY;
  for (std::size_t i = 0; i < sc.fluid.size(); ++i) {
    const Region& r = sc.fluid[i];
    std::vector<Point> corners = r.shape == Region::Shape::Polygon ? r.polygon : std::vector<Point>{r.min, r.max};
    for (const Point& c : corners) {
      if (!inside_domain(c.x, c.z))
        throw SceneError(source + ": fluid[" + std::to_string(i) + "]: reaches (" + Section::fmt(c.x) + ", " +
                         Section::fmt(c.z) + "), outside the domain [" + Section::fmt(sc.domain_min.x) + ", " +
                         Section::fmt(sc.domain_max.x) + "] x [" + Section::fmt(sc.domain_min.z) + ", " +
                         Section::fmt(sc.domain_max.z) + "]");
      top_z = std::max(top_z, c.z);
      bottom_z = std::min(bottom_z, c.z);
    }
    double w = r.shape == Region::Shape::Polygon ? INFINITY : std::min(r.max.x - r.min.x, r.max.z - r.min.z);
    if (w < sc.dp) throw SceneError(source + ": fluid[" + std::to_string(i) + "]: thinner than one particle (dp = " + Section::fmt(sc.dp) + " m)");
  }
  const double gmag = std::hypot(g.x, g.z);
  const double column = top_z - bottom_z;
  if (sc.reference_depth <= 0) sc.reference_depth = column;
  if (sc.expected_speed <= 0) {
    // Free fall over the tallest column, unless a wave-maker sets the flow: then linear theory's crest
    // orbital speed (pi H/T) coth(kh) of the largest wave asked for.
    double orbital = 0;
    for (const auto& w : sc.walls)
      if (w.motion.type == MotionSpec::Type::Piston && w.motion.piston.period > 0 && w.motion.piston.height > 0) {
        const PistonSpec& ps = w.motion.piston;
        const double k = wavenumber(2 * 3.141592653589793 / ps.period, ps.depth, gmag);
        orbital = std::max(orbital, 3.141592653589793 * ps.height / ps.period / std::tanh(k * ps.depth));
      }
    sc.expected_speed = orbital > 0 ? orbital : std::sqrt(2 * gmag * column);
  }
  const double c0 = has_c0 ? c0_given : sc.c0_coef * std::sqrt(gmag * sc.reference_depth);
  if (!(c0 > 0)) throw SceneError(source + ": physics.c0: resolves to zero; set physics.c0 or physics.reference_depth");
  if (c0 < 10 * sc.expected_speed)
    throw SceneError(source + ": physics.c0: " + Section::fmt(c0) + " m/s is below 10 x the expected flow speed (" +
                     Section::fmt(sc.expected_speed) + " m/s); weak compressibility needs c0 >= " +
                     Section::fmt(10 * sc.expected_speed) + " m/s (raise physics.c0_coef or physics.c0)");
  po.dp = static_cast<real>(sc.dp);
  po.h = static_cast<real>(sc.h_factor * sc.dp);
  for (auto& w : sc.walls) {
    if (w.motion.type != MotionSpec::Type::Piston) continue;
    PistonSpec& ps = w.motion.piston;
    ps.gravity = gmag;
    if (ps.gauge_distance < 0) ps.gauge_distance = 4 * po.h;  // a few smoothing lengths: clear of the paddle's kernel
    if (ps.coupling && ps.coupling->t_end() < sc.t_end - 1e-9)
      throw SceneError(source + ": time.end: " + Section::fmt(sc.t_end) + " s is beyond the coupling file " +
                       ps.coupling->path() + ", which covers 0 to " + Section::fmt(ps.coupling->t_end()) +
                       " s; shorten time.end or run the far field longer");
    if (w.region.shape != Region::Shape::Box)
      throw SceneError(source + ": wall \"" + w.name + "\": a piston must be a box (its face is the box's max x)");
    const PistonWavemaker maker(ps);
    if (const std::string why = maker.refusal(); !why.empty())
      throw SceneError(source + ": wall \"" + w.name + "\": motion." + why);
    for (const std::string& warn : maker.warnings()) sc.warnings.push_back("wall \"" + w.name + "\": " + warn);
  }
  po.eos = TaitEOS(static_cast<real>(rho0), static_cast<real>(c0), static_cast<real>(gamma));
  for (const auto& gs : sc.gauges)
    if (gs.kind != GaugeSpec::Kind::SurgeFront && gs.kind != GaugeSpec::Kind::Force && !inside_domain(gs.position.x, gs.kind == GaugeSpec::Kind::Elevation ? sc.domain_min.z : gs.position.z))
      throw SceneError(source + ": gauge \"" + gs.name + "\": position outside the domain");
  const double n_particles = (sc.domain_max.x - sc.domain_min.x) * (sc.domain_max.z - sc.domain_min.z) / (sc.dp * sc.dp);
  if (n_particles > 2e9) throw SceneError(source + ": resolution.dp: " + Section::fmt(sc.dp) + " m would put up to " + Section::fmt(n_particles) + " particles in the domain; the limit is 2e9");

  std::ostringstream resolved;
  resolved << root;
  sc.resolved_toml = resolved.str();
  return sc;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path, overrides);
}

}  // namespace sph
