#include "sph/scene/scene.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sys/resource.h>
#include <unistd.h>
#include <optional>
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

  // A misspelt optional key leaves its default in place, and the error that follows is about something
  // else (a gauge whose `knd` is ignored asks for a pressure gauge's position): when a key is missing, a
  // key present but not read that is one edit away from a key this table looked for and did not find is
  // reported first. (Keys read later are not known yet; no two valid keys of a table are one edit apart
  // except sps_cs and sps_ci, which are read one after the other.)
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    if (t_ && what.rfind("missing", 0) == 0)
      for (auto&& [k, v] : *t_) {
        const std::string present(k.str());
        if (known_.count(present) || present.size() < 3) continue;
        for (const std::string& wanted : known_)
          if (!t_->contains(wanted) && edits(present, wanted) <= 1)
            throw SceneError(source_ + ": " + qualified(present) + ": unknown key; did you mean " + wanted + "? (valid keys here: " +
                             join({known_.begin(), known_.end()}) + ")");
      }
    throw SceneError(source_ + ": " + qualified(key) + ": " + what);
  }
  // Edit distance with adjacent transpositions, ignoring case; stops counting at 3.
  static int edits(const std::string& a, const std::string& b) {
    const std::size_t n = a.size(), m = b.size();
    if ((n > m ? n - m : m - n) > 2) return 3;
    std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
    auto same = [](char x, char y) { return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y)); };
    for (std::size_t i = 1; i <= n; ++i)
      for (std::size_t j = 1; j <= m; ++j) {
        d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
        if (i > 1 && j > 1 && same(a[i - 1], b[j - 2]) && same(a[i - 2], b[j - 1])) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return std::min(d[n][m], 3);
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
  // The keys present in this table (read or not).
  std::vector<std::string> keys() const {
    std::vector<std::string> v;
    if (t_)
      for (auto&& [k, _] : *t_) v.emplace_back(k.str());
    return v;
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
        std::string guess;
        for (const std::string& k2 : valid)
          if (edits(key, k2) <= 2 && (guess.empty() || edits(key, k2) < edits(key, guess))) guess = k2;
        throw SceneError(source_ + ": " + qualified(key) + ": unknown key; " + (guess.empty() ? "" : "did you mean " + guess + "? ") +
                         "valid keys here: " + join(valid));
      }
    }
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }
  // Ten significant digits: enough that a value just beyond a limit does not print as the limit itself.
  static std::string fmt(double v) {
    std::ostringstream s;
    s << std::setprecision(10) << v;
    return s.str();
  }
  static std::string fmt(Point p) {
    std::ostringstream s;
    s << std::setprecision(10) << '[' << p.x << ", " << p.z << ']';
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
  std::string rest = path, done;  // done: the sections walked so far, for messages
  auto fail = [&](const std::string& what) { throw SceneError(source + ": --set " + text + ": " + what); };
  for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
    std::string part = rest.substr(0, dot);
    rest = rest.substr(dot + 1);
    if (part.empty() || rest.empty()) fail("empty key in '" + path + "'; expected section.key=value");
    // "wall[1]" addresses the second [[wall]] table.
    std::optional<long> index;
    if (const auto br = part.find('['); br != std::string::npos && part.back() == ']') {
      const std::string digits = part.substr(br + 1, part.size() - br - 2);
      std::size_t used = 0;
      try {
        index = std::stol(digits, &used);
      } catch (const std::exception&) {
      }
      if (!index || used != digits.size()) fail("'" + part + "': the index must be a whole number, as in wall[1]");
      part = part.substr(0, br);
    }
    const std::string here = done.empty() ? part : done + "." + part;
    toml::node* n = t->get(part);
    if (index) {
      toml::array* a = n ? n->as_array() : nullptr;
      if (!a || !a->is_array_of_tables()) fail("'" + here + "' is not an array of tables ([[" + part + "]])");
      if (*index < 0 || static_cast<std::size_t>(*index) >= a->size())
        fail("'" + here + "' has no entry [" + std::to_string(*index) + "]; valid: " + part + "[0] to " + part + "[" +
             std::to_string(a->size() - 1) + "]");
      n = a->get(static_cast<std::size_t>(*index));
    }
    if (!n) { t->insert(part, toml::table{}); n = t->get(part); }
    if (!n->is_table()) fail("'" + here + "' is a value, not a section; set it whole (--set " + here + "=...)");
    t = n->as_table();
    done = index ? here + "[" + std::to_string(*index) + "]" : here;
  }
  t->insert_or_assign(rest, *parsed.get("v"));
}

// The first pair of non-adjacent edges of a closed outline that cross (proper crossings, as the even-odd
// fill sees them), or {-1, -1}. Edges sorted by their lowest x and swept, so that an outline of 10^5
// vertices (a digitised coastline) is checked in well under a second rather than 10^10 pair tests.
std::pair<long, long> first_crossing(const std::vector<Point>& poly) {
  const std::size_t n = poly.size();
  auto cross = [](Point a, Point b, Point c) { return (b.x - a.x) * (c.z - a.z) - (b.z - a.z) * (c.x - a.x); };
  auto edge = [&](std::size_t i) { return std::make_pair(poly[i], poly[(i + 1) % n]); };
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto lo_x = [&](std::size_t i) { return std::min(edge(i).first.x, edge(i).second.x); };
  auto hi_x = [&](std::size_t i) { return std::max(edge(i).first.x, edge(i).second.x); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lo_x(a) < lo_x(b); });
  std::vector<std::size_t> active;
  std::pair<long, long> found{-1, -1};
  for (std::size_t i : order) {
    const double x = lo_x(i);
    active.erase(std::remove_if(active.begin(), active.end(), [&](std::size_t j) { return hi_x(j) < x; }), active.end());
    const auto [a, b] = edge(i);
    for (std::size_t j : active) {
      const std::size_t d = i > j ? i - j : j - i;
      if (d == 1 || d == n - 1) continue;  // neighbours share a vertex
      const auto [c, e] = edge(j);
      if (std::max(a.z, b.z) < std::min(c.z, e.z) || std::max(c.z, e.z) < std::min(a.z, b.z)) continue;
      if (cross(a, b, c) * cross(a, b, e) < 0 && cross(c, e, a) * cross(c, e, b) < 0) {
        const std::pair<long, long> p{static_cast<long>(std::min(i, j)), static_cast<long>(std::max(i, j))};
        if (found.first < 0 || p < found) found = p;  // the same pair whatever the sweep order
      }
    }
    active.push_back(i);
  }
  return found;
}

Region read_region(Section& s, bool allow_tank) {
  Region r;
  const bool has_min = s.has("min"), has_max = s.has("max");
  const bool has_poly = s.has("polygon");
  std::string shape = s.choice("shape", has_poly ? "polygon" : "box",
                               allow_tank ? std::vector<std::string>{"box", "polygon", "tank"}
                                          : std::vector<std::string>{"box", "polygon"});
  if (shape == "polygon") {
    r.shape = Region::Shape::Polygon;
    if (has_min || has_max)
      s.fail(has_min ? "min" : "max", "not used by a polygon region; give either polygon = [[x, z], ...] or min and max "
                                      "(shape = \"box\")");
    const toml::node* n = s.node("polygon");
    if (!n) s.fail("polygon", "missing; shape = \"polygon\" needs polygon = [[x, z], ...] with at least three vertices");
    const toml::array* a = n->as_array();
    if (!a) s.fail("polygon", "expected an array of at least three [x, z] vertices, got " + type_name(*n));
    if (a->size() < 3)
      s.fail("polygon", "has " + std::to_string(a->size()) + (a->size() == 1 ? " vertex" : " vertices") +
                            "; valid: at least three [x, z] vertices (the outline closes itself)");
    for (const auto& v : *a) r.polygon.push_back(s.as_point("polygon", v, "m"));
    double area = 0, extent = 0;
    for (std::size_t i = 0; i < r.polygon.size(); ++i) {
      const Point& p = r.polygon[i];
      const Point& q = r.polygon[(i + 1) % r.polygon.size()];
      area += p.x * q.z - q.x * p.z;
      extent = std::max({extent, std::abs(p.x - r.polygon[0].x), std::abs(p.z - r.polygon[0].z)});
    }
    // (an area that overflows is left to the domain and size checks, which name the far vertex)
    if (std::isfinite(area) && (!(std::abs(area) > 1e-12 * extent * extent) || !(std::abs(area) > 1e-12)))
      s.fail("polygon", "encloses no area (vertices collinear or repeated); valid: an outline around the region");
    const auto [i, j] = first_crossing(r.polygon);
    if (i >= 0)
      s.fail("polygon", "edges " + std::to_string(i) + " and " + std::to_string(j) +
                            " cross; the outline must not intersect itself (edge k joins vertices k and k + 1)");
  } else {
    r.shape = shape == "tank" ? Region::Shape::Tank : Region::Shape::Box;
    if (has_poly) s.fail("polygon", "not used by a " + shape + " region; set shape = \"polygon\" or remove polygon");
    if (!has_min && !has_max) s.fail("min", "missing; a " + shape + " needs min = [x, z] and max = [x, z]");
    r.min = s.point("min", "m");
    r.max = s.point("max", "m");
    if (!(r.max.x > r.min.x) || !(r.max.z > r.min.z))
      s.fail("max", Section::fmt(r.max) + " must exceed " + s.qualified("min") + " = " + Section::fmt(r.min) +
                        " in both x and z (zero or negative size)");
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
  // interFoam's u in the band under the trough is 30-40 % below the wave's at H = 2 m (T = 4 and 7 s, also on
  // a uniform mesh); rows that follow it make a wave that loses its energy twice as fast along the flume. Its
  // water cells from max(H, 1.5 m) below the nominal trough up take the linear shape instead (README). The hole
  // reached 1.1-1.3 m below the trough at H = 1 and 2 m alike (T = 4 s; 1.3 m at T = 7 s, H = 2 m; the far
  // field's cells 0.2-0.3 m tall there), so a band of H alone would start inside it at H = 1 m.
  if (ps.coupling_mode == PistonSpec::CouplingMode::Profile) {
    constexpr double kHoleDepth = 1.5;  // m
    const double trough = meta.depth - 0.5 * meta.wave_height;
    const double band = m.number("profile_linear_band", std::min(std::max(meta.wave_height, kHoleDepth), trough),
                                 "m (below the far field's trough; 0 follows the far field's u)",
                                 0, trough);
    if (band > 0) ps.coupling = ps.coupling->with_linear_shape_above(trough - band);
  } else if (m.has("profile_linear_band")) {
    m.fail("profile_linear_band", "applies to coupling_mode = \"profile\" only (a flux piston has no rows to shape); valid: remove it, or set coupling_mode = \"profile\"");
  }
  ps.transfer_correction = m.boolean("transfer_correction", true);
  ps.signal_gain = m.number("signal_gain", 1, "(a factor on the far field's paddle signal)", 0.5, 2.0);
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
  sc.max_particles = res.number("max_particles", 1e8, "particles (a guard against a mistyped dp)", 1, 4e9);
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
  const std::string diff = ph.choice("density_diffusion", "none", {"none", "molteni2009", "fourtakas2019", "antuono2010"});
  po.diffusion = diff == "molteni2009"     ? DiffusionKind::Molteni2009
                 : diff == "fourtakas2019" ? DiffusionKind::Fourtakas2019
                 : diff == "antuono2010"   ? DiffusionKind::Antuono2010
                                           : DiffusionKind::None;
  po.delta = static_cast<real>(ph.number("delta", 0.1, "(-)", 0, 1));
  po.boundary = ph.choice("boundary", "dbc", {"dbc", "adami2012"}) == "adami2012" ? BoundaryKind::Adami2012 : BoundaryKind::Dbc;
  po.xsph_eps = static_cast<real>(ph.number("xsph", 0.0, "(-)", 0, 1));
  po.shifting = static_cast<real>(ph.number("shifting", 0.0, "(-)", 0, 10));
  po.gradient_correction = ph.choice("gradient_correction", "none", {"none", "bonet_lok1999"}) == "bonet_lok1999"
                               ? GradientCorrection::BonetLok1999
                               : GradientCorrection::None;
  sc.shepard_every = ph.integer("shepard_every", 0, 0, 1000000);
  const double rho0 = ph.number("rho0", 1000, "kg/m^3", 0, INFINITY, true);
  const double gamma = ph.number("gamma", 7, "(-)", 1, 20);
  const Point g = ph.has("gravity") ? ph.point("gravity", "m/s^2") : Point{0, -9.81};
  if (!(std::hypot(g.x, g.z) <= 1000))
    ph.fail("gravity", Section::fmt(g) + " m/s^2 is beyond 1000 m/s^2 (about 100 g); valid: [gx, gz] in m/s^2, usually [0, -9.81]");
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
    if (!a) top.fail(key, "expected an array of tables ([[" + key + "]] sections), got " + type_name(*n));
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string name = key + "[" + std::to_string(i) + "]";
      if (!a->get(i)->is_table())
        top.fail(name, "expected a table (a [[" + key + "]] section or { ... }), got " + type_name(*a->get(i)) + " (" +
                           render(*a->get(i)) + ")");
      Section s(a->get(i)->as_table(), name, source);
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
    if (s.has("layers")) w.layers = s.integer("layers", 3, 1, 20);
    w.two_sided = s.boolean("two_sided", false);
    if (w.two_sided && w.region.shape != Region::Shape::Box)
      s.fail("two_sided", "needs shape = \"box\" (its halves are split at the box's mid-planes); valid: false for a " +
                              std::string(w.region.shape == Region::Shape::Tank ? "tank" : "polygon"));
    Section m = s.table("motion");
    if (!m.has("type") && !m.keys().empty())
      m.fail("type", "missing; the motion table sets " + Section::join(m.keys()) +
                         " but no type; valid: none, sinusoidal, piston");
    const std::string mt = m.choice("type", "none", {"none", "sinusoidal", "piston"});
    if (mt == "piston") {
      w.motion.type = MotionSpec::Type::Piston;
      PistonSpec& ps = w.motion.piston;
      const bool theory_given = m.has("theory");
      const std::string theory = m.choice("theory", "biesel", {"biesel", "madsen", "schaffer1996", "series", "coupled"});
      ps.theory = theory == "madsen"         ? PistonSpec::Theory::Madsen
                  : theory == "schaffer1996" ? PistonSpec::Theory::Schaffer1996
                  : theory == "series"       ? PistonSpec::Theory::Series
                  : theory == "coupled"      ? PistonSpec::Theory::Coupled
                                             : PistonSpec::Theory::Biesel;
      ps.depth = m.required_number("depth", "m", 0, INFINITY, true);
      if (ps.depth < 2 * sc.dp)
        m.fail("depth", Section::fmt(ps.depth) + " m is less than two particles (resolution.dp = " + Section::fmt(sc.dp) +
                            " m); valid: the still-water depth at the paddle, at least 2 dp");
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
        for (const char* key : {"height", "period"})
          if (!m.has(key))
            m.fail(key, "missing; a " + theory + " piston" + (theory_given ? "" : " (the default theory)") +
                            " needs height (m) and period (s) of its wave");
        // height = 0: the paddle only absorbs (a free-decay test's sea); period sets its filters' time scale
        ps.height = m.required_number("height", "m", 0, INFINITY);
        ps.period = m.required_number("period", "s", 0, INFINITY, true);
        // The wave has to exist on the particle lattice: a wavelength of a few particles at the least.
        const double gm = std::hypot(g.x, g.z);
        const double length = 2 * 3.141592653589793 / wavenumber(2 * 3.141592653589793 / ps.period, ps.depth, gm);
        if (gm > 0 && std::isfinite(gm) && !std::isfinite(length))
          m.fail("period", Section::fmt(ps.period) + " s gives no finite wavelength at depth " + Section::fmt(ps.depth) +
                               " m (" + m.qualified("depth") + ") and |g| = " + Section::fmt(gm) +
                               " m/s^2 (physics.gravity); valid: a period of a wave the flume can hold");
        if (gm > 0 && std::isfinite(gm) && !(length >= 4 * sc.dp))
          m.fail("period", Section::fmt(ps.period) + " s gives a wavelength of " + Section::fmt(length) + " m at depth " +
                               Section::fmt(ps.depth) + " m, shorter than 4 particles (resolution.dp = " +
                               Section::fmt(sc.dp) + " m); valid: a period whose wave is at least 4 dp long");
        // Above the breaking limit no wave of that height exists to make (Miche 1944: H/L = 0.142 tanh kh);
        // between 80 % and 100 % of it the scene runs, with a warning.
        const double h_max = 0.142 * length * std::tanh(2 * 3.141592653589793 / length * ps.depth);
        if (gm > 0 && std::isfinite(gm) && ps.height > h_max)
          m.fail("height", Section::fmt(ps.height) + " m is above the breaking limit of a " + m.qualified("period") + " = " +
                               Section::fmt(ps.period) + " s wave in " + m.qualified("depth") + " = " + Section::fmt(ps.depth) +
                               " m of water, H = 0.142 L tanh(kh) = " + Section::fmt(h_max) +
                               " m (Miche 1944); valid: 0 < height <= " + Section::fmt(h_max) + " m");
        const std::string ab = m.choice("absorption", "long_wave", {"none", "long_wave", "linear"});
        ps.absorption = ab == "none" ? PistonSpec::Absorption::None : ab == "linear" ? PistonSpec::Absorption::Linear : PistonSpec::Absorption::LongWave;
        if (ps.height == 0 && ps.absorption == PistonSpec::Absorption::None)
          m.fail("height", "0 with absorption = \"none\" leaves a paddle that never moves; valid: height > 0, or an "
                           "absorbing paddle (absorption = \"long_wave\" or \"linear\"), or a wall without motion");
      }
      ps.phase = m.number("phase", 0, "rad");
      // The far field is already ramped: a coupled paddle follows it from rest unless asked otherwise.
      ps.ramp_periods = m.number("ramp_periods", ps.theory == PistonSpec::Theory::Coupled ? 0 : 2, "periods", 0, 1000);
      ps.gauge_distance = m.number("gauge_distance", -1, "m", 0, INFINITY);  // default set below from h
      ps.absorb_harmonics = m.boolean("absorb_harmonics", true);  // without absorption: unused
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
      if (other.name == gs.name) s.fail("name", "\"" + gs.name + "\" is used by another gauge; valid: a name of its own");
    const bool kind_given = s.has("kind");
    const std::string kind = s.choice("kind", "pressure", {"pressure", "velocity", "elevation", "surge_front", "force", "overtopping"});
    // force and overtopping: 1 + the index of the wall named by `wall`
    auto wall_index = [&]() {
      std::vector<std::string> names;
      for (const auto& w : sc.walls) names.push_back(w.name);
      if (!s.has("wall")) s.fail("wall", "missing; a " + kind + " gauge needs wall = \"NAME\", one of the scene's walls: " + Section::join(names));
      const std::string wall = s.string("wall", "");
      for (std::size_t i = 0; i < sc.walls.size(); ++i)
        if (sc.walls[i].name == wall) return static_cast<int>(i + 1);
      s.fail("wall", "\"" + wall + "\" is not a wall of this scene; walls: " + Section::join(names));
      return 0;
    };
    if (kind == "overtopping") {
      gs.kind = GaugeSpec::Kind::Overtopping;
      gs.wall = wall_index();
      const WallSpec& w = sc.walls[gs.wall - 1];
      if (w.region.shape != Region::Shape::Box || w.motion.type != MotionSpec::Type::None)
        s.fail("wall", "\"" + w.name + "\" is " + (w.motion.type != MotionSpec::Type::None ? "a moving wall" : "not a box") +
                           "; valid: a fixed box wall (the crest is its top, the line crossed its middle)");
      gs.position = {0.5 * (w.region.min.x + w.region.max.x), w.region.max.z};
      gs.count_above = 0.5 * (w.region.min.z + w.region.max.z);
    } else if (kind == "force") {
      gs.kind = GaugeSpec::Kind::Force;
      gs.wall = wall_index();
      if (s.has("min")) gs.seg_min = s.point("min", "m");
      if (s.has("max")) gs.seg_max = s.point("max", "m");
      if (!(gs.seg_min.x <= gs.seg_max.x && gs.seg_min.z <= gs.seg_max.z))
        s.fail("max", Section::fmt(gs.seg_max) + " is below " + s.qualified("min") + " = " + Section::fmt(gs.seg_min) +
                          " in x or z; valid: the segment's box, min <= max");
    } else if (kind == "surge_front") {
      gs.kind = GaugeSpec::Kind::SurgeFront;
      gs.origin = s.number("origin", 0, "m");
    } else if (kind == "elevation") {
      gs.kind = GaugeSpec::Kind::Elevation;
      gs.position = {s.required_number("x", "m"), 0};
      gs.still_water_level = s.number("still_water_level", 0, "m (z subtracted from the surface level)");
    } else {
      gs.kind = kind == "velocity" ? GaugeSpec::Kind::Velocity : GaugeSpec::Kind::Pressure;
      if (!s.has("position")) {
        // Without kind a gauge is a pressure gauge: keys of another kind mean the kind was left out.
        std::string hint;
        const std::vector<std::string> present = s.keys();
        for (const auto& [key, other] : {std::pair{"x", "elevation"}, {"still_water_level", "elevation"}, {"origin", "surge_front"},
                                         {"wall", "force"}})
          if (!kind_given && hint.empty() && std::find(present.begin(), present.end(), std::string(key)) != present.end())
            hint = "; its key " + std::string(key) + " is " + (other[0] == 'e' ? "an " : "a ") + other + " gauge's: set kind = \"" + other + "\"";
        s.fail("position", kind_given ? "missing; a " + kind + " gauge needs position = [x, z] in m"
                                      : "missing; a gauge without kind is a pressure gauge and needs position = [x, z] in m" +
                                            (hint.empty() ? " (kind: pressure, velocity, elevation, surge_front, force, overtopping)" : hint));
      }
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
  auto fail_at = [&](const std::string& key, const std::string& what) { throw SceneError(source + ": " + key + ": " + what); };
  const auto fmt = [](auto v) { return Section::fmt(v); };
  const std::string domain_text = "outside the domain, domain.min = " + fmt(sc.domain_min) + " to domain.max = " + fmt(sc.domain_max);
  if (sc.fluid.empty()) fail_at("fluid", "no [[fluid]] region; a scene needs at least one");
  auto inside_domain = [&](double x, double z) {
    return x >= sc.domain_min.x && x <= sc.domain_max.x && z >= sc.domain_min.z && z <= sc.domain_max.z;
  };
  double top_z = -INFINITY, bottom_z = INFINITY;
  for (std::size_t i = 0; i < sc.fluid.size(); ++i) {
    const Region& r = sc.fluid[i];
    const std::string at = "fluid[" + std::to_string(i) + "]";
    const bool poly = r.shape == Region::Shape::Polygon;
    const std::vector<Point> corners = poly ? r.polygon : std::vector<Point>{r.min, r.max};
    for (std::size_t k = 0; k < corners.size(); ++k) {
      const Point& c = corners[k];
      if (!inside_domain(c.x, c.z))
        fail_at(poly ? at + ".polygon" : at + (k == 0 ? ".min" : ".max"),
                (poly ? "vertex " + std::to_string(k) + " " : std::string()) + fmt(c) + " is " + domain_text +
                    "; valid: fluid that starts inside the domain");
      top_z = std::max(top_z, c.z);
      bottom_z = std::min(bottom_z, c.z);
    }
    if (!poly && std::min(r.max.x - r.min.x, r.max.z - r.min.z) < sc.dp)
      fail_at(at + ".max", fmt(r.max) + " is less than one particle from " + at + ".min = " + fmt(r.min) +
                               " in x or z (resolution.dp = " + fmt(sc.dp) + " m); valid: a box at least dp wide and high");
  }
  const double gmag = std::hypot(g.x, g.z);
  const double column = top_z - bottom_z;
  const bool reference_given = sc.reference_depth > 0;
  if (!reference_given) sc.reference_depth = column;
  std::string speed_from = "physics.expected_speed";
  if (sc.expected_speed <= 0) {
    // Free fall over the tallest column, unless a wave-maker sets the flow: then linear theory's crest
    // orbital speed (pi H/T) coth(kh) of the largest wave asked for.
    double orbital = 0;
    for (std::size_t i = 0; i < sc.walls.size(); ++i) {
      const WallSpec& w = sc.walls[i];
      if (w.motion.type == MotionSpec::Type::Piston && w.motion.piston.period > 0 && w.motion.piston.height > 0) {
        const PistonSpec& ps = w.motion.piston;
        const double k = wavenumber(2 * 3.141592653589793 / ps.period, ps.depth, gmag);
        const double u = 3.141592653589793 * ps.height / ps.period / std::tanh(k * ps.depth);
        if (!(u <= orbital)) {
          orbital = u;
          speed_from = "the crest orbital speed of the wave of wall[" + std::to_string(i) + "].motion, H = " +
                       fmt(ps.height) + " m, T = " + fmt(ps.period) + " s";
        }
      }
    }
    sc.expected_speed = orbital > 0 || std::isnan(orbital) ? orbital : std::sqrt(2 * gmag * column);
    if (!(orbital > 0 || std::isnan(orbital)))
      speed_from = "free fall over the fluid's height, sqrt(2 g H) with H = " + fmt(column) +
                   " m; set physics.expected_speed for a slower flow";
  }
  const double c0 = has_c0 ? c0_given : sc.c0_coef * std::sqrt(gmag * sc.reference_depth);
  const std::string c0_from =
      has_c0 ? "physics.c0"
             : "physics.c0_coef " + fmt(sc.c0_coef) + " x sqrt(g h) with |g| = " + fmt(gmag) + " m/s^2 and h = " +
                   (reference_given ? "physics.reference_depth = " : "the fluid's height ") + fmt(sc.reference_depth) + " m";
  if (!(c0 > 0) || !std::isfinite(c0))
    fail_at("physics.c0", "resolves to " + fmt(c0) + " m/s (" + c0_from + "); valid: a finite c0 > 0: set physics.c0, "
            "physics.reference_depth or a non-zero physics.gravity");
  if (!(c0 >= 10 * sc.expected_speed))
    fail_at("physics.c0", fmt(c0) + " m/s (" + c0_from + ") is below 10 x the expected flow speed " + fmt(sc.expected_speed) +
                              " m/s (" + speed_from + "); weak compressibility needs c0 >= " + fmt(10 * sc.expected_speed) +
                              " m/s (raise physics.c0_coef or physics.c0)");
  po.dp = static_cast<real>(sc.dp);
  po.h = static_cast<real>(sc.h_factor * sc.dp);

  // Where each wall's particles can be: its region, its layers, and the travel of a moving wall.
  struct Box { double x0, z0, x1, z1; };
  std::vector<Box> wall_box;
  std::size_t bodies = 0;
  for (std::size_t i = 0; i < sc.walls.size(); ++i) {
    WallSpec& w = sc.walls[i];
    const std::string at = "wall[" + std::to_string(i) + "]";
    // A layered paddle's rows slide past each other and overrun fluid at the steps between their faces; a
    // particle inside a row thinner than the kernel's reach is pushed by the wall particles on one side only.
    // Measured at T = 4 s, 2h = 3.4 dp: 3 columns let fluid through to behind the paddle, 5 did not.
    const bool layered = w.motion.type == MotionSpec::Type::Piston && w.motion.piston.layered();
    const int min_layers = layered ? static_cast<int>(std::ceil(2 * sc.h_factor - 1e-9)) + 1 : 1;
    if (w.layers == 0) w.layers = std::max(3, min_layers);
    if (w.layers < min_layers)
      fail_at(at + ".layers", std::to_string(w.layers) + " columns (" + fmt(w.layers * sc.dp) + " m) for the \"profile\" paddle \"" +
                                  w.name + "\" are thinner than the kernel's reach 2h = " + fmt(2 * sc.h_factor * sc.dp) +
                                  " m: fluid its rows overrun gets through; valid: layers >= " + std::to_string(min_layers) +
                                  " (the default for this paddle), or coupling_mode = \"flux_piston\"");
    double travel = 0;
    if (w.motion.type == MotionSpec::Type::Sinusoidal) travel = 2 * w.motion.amplitude;
    if (w.motion.type == MotionSpec::Type::Piston) {
      PistonSpec& ps = w.motion.piston;
      ps.gravity = gmag;
      if (ps.gauge_distance < 0) ps.gauge_distance = 4 * po.h;  // a few smoothing lengths: clear of the paddle's kernel
      if (ps.coupling && ps.coupling->t_end() < sc.t_end - 1e-9)
        fail_at("time.end", fmt(sc.t_end) + " s is beyond the coupling file " + ps.coupling->path() + ", which covers 0 to " +
                                fmt(ps.coupling->t_end()) + " s; shorten time.end or run the far field longer");
      if (w.region.shape != Region::Shape::Box)
        fail_at(at + ".shape", "a piston (wall \"" + w.name + "\") must be a box; its face is the box's max x");
      const PistonWavemaker maker(ps);
      // The linear absorber meets the gauge's lead kd with one first-order lag: it cannot make much past 60 deg
      // without a gain that amplifies the gauge's noise (1/cos of the lag).
      const double kd = maker.wavenumber() * ps.gauge_distance, max_kd = 3.141592653589793 / 3;
      if (ps.absorption == PistonSpec::Absorption::Linear && kd > max_kd)
        fail_at(at + ".motion.gauge_distance",
                fmt(ps.gauge_distance) + " m puts the absorption gauge kd = " + fmt(kd * 60 / max_kd) +
                    " deg ahead of the paddle for the " + fmt(ps.period) + " s wave (absorption = \"linear\"); valid: "
                    "gauge_distance <= " + fmt(max_kd / maker.wavenumber()) +
                    " m (a sixth of the wavelength; the default is 4 h), or absorption = \"long_wave\"");
      for (const std::string& warn : maker.warnings()) sc.warnings.push_back("wall \"" + w.name + "\": " + warn);
      travel = 2 * maker.stroke() + 2 * ps.depth;
    }
    if (w.motion.type != MotionSpec::Type::None) {
      const double n = layered ? std::max(1.0, std::round((w.region.max.z - w.region.min.z) / sc.dp)) : 1.0;
      if (bodies + n > 65535)
        fail_at(layered ? at + ".motion.coupling_mode" : "wall",
                (layered ? "\"profile\" moves each of the paddle's " + fmt(n) + " particle rows (resolution.dp = " + fmt(sc.dp) +
                            " m) as a body of its own; "
                      : std::string()) +
                    "the scene has more than 65535 moving bodies, the limit (raise resolution.dp" +
                    (layered ? " or use coupling_mode = \"flux_piston\")" : ")"));
      bodies += static_cast<std::size_t>(n);
    }
    Point lo = w.region.min, hi = w.region.max;
    if (w.region.shape == Region::Shape::Polygon) {
      lo = hi = w.region.polygon.front();
      for (const Point& q : w.region.polygon) {
        lo = {std::min(lo.x, q.x), std::min(lo.z, q.z)};
        hi = {std::max(hi.x, q.x), std::max(hi.z, q.z)};
      }
    }
    const double pad = (w.layers + 1) * sc.dp + std::abs(travel);
    wall_box.push_back({lo.x - pad, lo.z - pad, hi.x + pad, hi.z + pad});
  }
  po.eos = TaitEOS(static_cast<real>(rho0), static_cast<real>(c0), static_cast<real>(gamma));

  for (std::size_t i = 0; i < sc.gauges.size(); ++i) {
    const GaugeSpec& gs = sc.gauges[i];
    const std::string at = "gauge[" + std::to_string(i) + "]", named = " (gauge \"" + gs.name + "\")";
    const std::string x_range = "outside the domain in x, domain.min = " + fmt(sc.domain_min) + " to domain.max = " + fmt(sc.domain_max);
    if (gs.kind == GaugeSpec::Kind::Elevation && !inside_domain(gs.position.x, sc.domain_min.z))
      fail_at(at + ".x", fmt(gs.position.x) + " m" + named + " is " + x_range + "; valid: a vertical line inside the domain");
    if ((gs.kind == GaugeSpec::Kind::Pressure || gs.kind == GaugeSpec::Kind::Velocity) && !inside_domain(gs.position.x, gs.position.z))
      fail_at(at + ".position", fmt(gs.position) + named + " is " + domain_text + "; valid: a point inside the domain");
    if (gs.kind == GaugeSpec::Kind::SurgeFront && !inside_domain(gs.origin, sc.domain_min.z))
      fail_at(at + ".origin", fmt(gs.origin) + " m" + named + " is " + x_range + "; valid: the x of a wall face inside the domain");
    if (gs.kind == GaugeSpec::Kind::Force) {
      const Box& b = wall_box[gs.wall - 1];
      if (gs.seg_max.x < b.x0 || gs.seg_min.x > b.x1 || gs.seg_max.z < b.z0 || gs.seg_min.z > b.z1)
        fail_at(at + ".min", "the segment from " + at + ".min = " + fmt(gs.seg_min) + " to " + at + ".max = " + fmt(gs.seg_max) +
                                 named + " misses wall \"" +
                                 sc.walls[gs.wall - 1].name + "\", whose particles lie within " + fmt(Point{b.x0, b.z0}) +
                                 " to " + fmt(Point{b.x1, b.z1}) + "; valid: min and max around a part of that wall");
    }
  }

  // Valid but absurd: refused here, before any particle is made, rather than by the allocator hours later.
  // Particles: an upper bound from each region's lattice (what build_particles places, before fluid next
  // to walls is dropped).
  const double dp = sc.dp;
  auto lattice = [&](Point lo, Point hi) {
    return std::max(1.0, std::round((hi.x - lo.x) / dp)) * std::max(1.0, std::round((hi.z - lo.z) / dp));
  };
  auto bounds = [](const Region& r) {
    if (r.shape != Region::Shape::Polygon) return std::make_pair(r.min, r.max);
    Point lo = r.polygon.front(), hi = lo;
    for (const Point& q : r.polygon) {
      lo = {std::min(lo.x, q.x), std::min(lo.z, q.z)};
      hi = {std::max(hi.x, q.x), std::max(hi.z, q.z)};
    }
    return std::make_pair(lo, hi);
  };
  auto where = [&](const std::string& key, const Region& r) {
    return r.shape == Region::Shape::Polygon ? key + " (" + key + ".polygon)"
                                             : key + " (" + key + ".min = " + fmt(r.min) + ", " + key + ".max = " + fmt(r.max) + ")";
  };
  double n_total = 0, n_most = -1;
  std::string most, most_where;
  auto count = [&](const std::string& key, const Region& r, double n) {
    n_total += n;
    if (!(n <= n_most)) { n_most = n; most = key; most_where = where(key, r); }
  };
  for (std::size_t i = 0; i < sc.fluid.size(); ++i) {
    const auto [lo, hi] = bounds(sc.fluid[i]);
    count("fluid[" + std::to_string(i) + "]", sc.fluid[i], lattice(lo, hi));
  }
  for (std::size_t i = 0; i < sc.walls.size(); ++i) {
    const WallSpec& w = sc.walls[i];
    const auto [lo, hi] = bounds(w.region);
    const double nx = std::max(1.0, std::round((hi.x - lo.x) / dp)), nz = std::max(1.0, std::round((hi.z - lo.z) / dp));
    const double n = w.motion.type == MotionSpec::Type::Piston ? w.layers * nz
                     : w.region.shape == Region::Shape::Tank  ? w.layers * (nx + 2 * (nz + w.layers))
                                                              : lattice(lo, hi);
    count("wall[" + std::to_string(i) + "]", w.region, n);
  }
  const double max_particles = sc.max_particles;
  const std::string dp_text = "resolution.dp = " + fmt(dp) + " m";
  if (!(n_total <= max_particles))
    fail_at("resolution.dp", fmt(dp) + " m makes up to " + fmt(n_total) + " particles, most of them in " + most_where +
                                 "; the limit is " + fmt(max_particles) +
                                 " (resolution.max_particles); raise dp or shrink " + most);
  // The neighbour grid: cells of 2h over the domain and every wall's reach.
  Box grid{sc.domain_min.x, sc.domain_min.z, sc.domain_max.x, sc.domain_max.z};
  std::vector<std::string> beyond;
  for (std::size_t i = 0; i < wall_box.size(); ++i) {
    const Box& b = wall_box[i];
    if (b.x0 < grid.x0 || b.z0 < grid.z0 || b.x1 > grid.x1 || b.z1 > grid.z1)
      beyond.push_back(where("wall[" + std::to_string(i) + "]", sc.walls[i].region) +
                       (sc.walls[i].motion.type == MotionSpec::Type::None ? "" : " with its motion"));
    grid = {std::min(grid.x0, b.x0), std::min(grid.z0, b.z0), std::max(grid.x1, b.x1), std::max(grid.z1, b.z1)};
  }
  const double cell = 2 * sc.h_factor * dp;
  const double cells = std::ceil((grid.x1 - grid.x0) / cell + 2) * std::ceil((grid.z1 - grid.z0) / cell + 2);
  if (!(cells <= 2147483647.0))
    fail_at("domain", "the neighbour grid over the domain (domain.min = " + fmt(sc.domain_min) + ", domain.max = " +
                          fmt(sc.domain_max) + ")" + (beyond.empty() ? std::string() : " and the reach of " + Section::join(beyond)) +
                          ", " + fmt(Point{grid.x0, grid.z0}) + " to " + fmt(Point{grid.x1, grid.z1}) + " m in cells of 2h = " +
                          fmt(cell) + " m, would have " + fmt(cells) + " cells; the limit is 2^31 (shrink domain.min/max" +
                          (beyond.empty() ? "" : " or those walls") + ", or raise " + dp_text + ")");
  // Memory: about 200 bytes a particle (fields, derivatives, neighbour scratch) and 8 a cell, within the
  // machine's memory and this process's limit.
  double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  std::string memory_from = "this machine's memory";
  struct rlimit lim {};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && static_cast<double>(lim.rlim_cur) < memory) {
    memory = static_cast<double>(lim.rlim_cur);
    memory_from = "this process's memory limit";
  }
  const double need = 200 * n_total + 8 * cells;
  if (memory > 0 && need > memory)
    fail_at("resolution.dp", fmt(dp) + " m makes up to " + fmt(n_total) + " particles (most in " + most_where + ") and " + fmt(cells) +
                                 " grid cells, about " + fmt(std::round(need / 1e8) / 10) + " GB, more than " + memory_from +
                                 " (" + fmt(std::round(memory / 1e8) / 10) + " GB); raise dp or shrink the domain");
  // Time steps: dt <= cfl h / c0, so the run takes at least t_end c0 / (cfl h) steps.
  const double dt_max = sc.cfl * sc.h_factor * dp / c0;
  const double steps = sc.t_end / dt_max;
  if (!(steps <= 1e12))
    fail_at("time.end", fmt(sc.t_end) + " s in time steps of at most " + fmt(dt_max) + " s (time.cfl x h / c0, c0 = " + fmt(c0) +
                            " m/s from " + c0_from + ") is at least " + fmt(steps) +
                            " steps; the limit is 1e12 (shorten time.end, or check resolution.dp and physics.c0)");
  const struct { const char* key; double interval, limit; const char* what, *zero; } outputs[] = {
      {"output.gauge_interval", sc.gauge_interval, 1e8, "gauge samples", "0 (every step)"},
      {"output.snapshot_interval", sc.snapshot_interval, 1e5, "snapshot files", "0 (off)"},
      {"output.checkpoint_interval", sc.checkpoint_interval, 1e6, "checkpoints", "0 (off)"}};
  for (const auto& o : outputs)
    if (o.interval > 0 && !(sc.t_end / o.interval <= o.limit))
      fail_at(o.key, fmt(o.interval) + " s makes " + fmt(sc.t_end / o.interval) + " " + o.what + " over time.end = " +
                         fmt(sc.t_end) + " s; valid: " + o.zero + " or at least time.end / " + fmt(o.limit) + " = " +
                         fmt(sc.t_end / o.limit) + " s");

  std::ostringstream resolved;
  resolved << root;
  sc.resolved_toml = resolved.str();
  return sc;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneError(path + ": cannot open the scene file: it is a directory; valid: a TOML file (scenes/*.toml)");
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open the scene file (missing or unreadable); valid: a TOML file (scenes/*.toml)");
  std::stringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path, overrides);
}

}  // namespace sph
