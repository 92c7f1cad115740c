// Scene files: TOML -> Scene with every key and range checked, and the canonical form
// (docs/scenes.md). Errors name the key path and point at file:line:column.
#include "grantraj/generator/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <map>
#include <numbers>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "grantraj/error.hpp"

namespace grantraj::gen {

namespace {

constexpr double kPi = std::numbers::pi;
// The FIRE overlap removal of the initial state is tested up to 0.61; random close packing is ~0.64.
constexpr double kPhiGrowthMax = 0.61;
constexpr double kPhiRcp = 0.64;
// More steps than this cannot be counted safely in int64 step arithmetic (and no run is that long).
constexpr double kMaxSteps = 1e15;

//! Shortest decimal that reads back to the same double.
std::string shortest(double x) {
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  (void)ec;
  return std::string(buf.data(), end);
}

//! A derived value in a message (limits, collision times).
std::string approx(double x) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%.6g", x);
  return buf.data();
}

//! A TOML float literal: the shortest round-trip form, with ".0" where it would read as an integer.
std::string toml_float(double x) {
  std::string s = shortest(x);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 'n': inf, nan
  return s;
}

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      std::array<char, 8> buf{};
      std::snprintf(buf.data(), buf.size(), "\\u%04x", static_cast<unsigned>(u));
      out += buf.data();
    } else {
      out += c;
    }
  }
  return out + "\"";
}

const char* type_name(toml::node_type t) {
  switch (t) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

//! Mass of a grain of diameter d.
double grain_mass(double density, double d) { return density * kPi * d * d * d / 6; }

//! omega0^2 = kn / m_eff of a head-on pair of two grains of diameter d.
double omega0_sq(const Scene& s, double d) { return s.kn / (grain_mass(s.density, d) / 2); }

//! Restitution of a head-on pair of unit grains under damping gamma (0 when overdamped).
double restitution(const Scene& s, double gamma) {
  const double w2 = omega0_sq(s, 1.0) - gamma * gamma / 4;
  return w2 > 0 ? std::exp(-kPi * gamma / (2 * std::sqrt(w2))) : 0.0;
}

struct Entry {
  std::string_view key;
  std::function<void(const toml::node&, const std::string&)> read;
};

class Parser {
 public:
  explicit Parser(std::string where) : where_(where.empty() ? "scene" : std::move(where)) {}

  Scene parse(const std::string& text, const std::vector<SceneOverride>& overrides) {
    toml::table root;
    try {
      root = toml::parse(text, where_);
    } catch (const toml::parse_error& e) {
      throw DataError("TOML syntax error: " + std::string(e.description()), at(e.source().begin));
    }
    for (const SceneOverride& o : overrides) apply(root, o);
    Scene s;
    bool en_given = false, gamma_given = false;
    read_table(
        root, "",
        {{"name", [&](auto& n, auto& p) { s.name = string(n, p); }},
         {"box",
          [&](auto& n, auto& p) {
            read_table(n, p, {{"L", number_into(s.L)}});
          }},
         {"particles",
          [&](auto& n, auto& p) {
            read_table(n, p,
                       {{"phi", number_into(s.phi)},
                        {"diameter", [&](auto& dn, auto& dp) { diameter(dn, dp, s); }},
                        {"density", number_into(s.density)}});
          }},
         {"contact",
          [&](auto& n, auto& p) {
            read_table(n, p,
                       {{"kn", number_into(s.kn)},
                        {"kt_over_kn", number_into(s.kt_over_kn)},
                        {"en",
                         [&](auto& vn, auto& vp) {
                           s.en = number(vn, vp);
                           en_given = true;
                         }},
                        {"gamma_n",
                         [&](auto& vn, auto& vp) {
                           s.gamma_n = number(vn, vp);
                           gamma_given = true;
                         }},
                        {"mu", number_into(s.mu)}});
          }},
         {"run",
          [&](auto& n, auto& p) {
            read_table(
                n, p,
                {{"dt", number_into(s.dt)},
                 {"shear_rate", number_into(s.shear_rate)},
                 {"method", [&](auto& vn, auto& vp) { s.method = method(vn, vp); }},
                 {"prep_strain", number_into(s.prep_strain)},
                 {"prod_strain", number_into(s.prod_strain)},
                 {"snapshot_every", [&](auto& vn, auto& vp) { s.snapshot_every = integer(vn, vp); }},
                 {"checkpoint_every", [&](auto& vn, auto& vp) { s.checkpoint_every = integer(vn, vp); }},
                 {"skin", number_into(s.skin)},
                 {"seed", [&](auto& vn, auto& vp) { s.seed = seed(vn, vp); }}});
          }},
         {"record", [&](auto& n, auto& p) {
            read_table(n, p,
                       {{"velocity", bool_into(s.record_velocity)},
                        {"angular_velocity", bool_into(s.record_angular_velocity)},
                        {"force", bool_into(s.record_force)},
                        {"contacts", bool_into(s.record_contacts)},
                        {"stress", bool_into(s.record_stress)},
                        {"nonaffine", bool_into(s.record_nonaffine)},
                        {"energy_balance", bool_into(s.record_energy_balance)}});
          }}});
    if (en_given && gamma_given)
      fail("contact.en and contact.gamma_n are both given: give one (gamma_n is derived from en otherwise)",
           "contact.gamma_n");
    if (gamma_given) {
      if (!(s.gamma_n >= 0)) fail(is("contact.gamma_n", s.gamma_n) + ": it must be >= 0", "contact.gamma_n");
      // en holds the restitution of a unit pair for any scene, so both forms describe it.
      s.en = restitution(s, s.gamma_n);
    } else {
      s.gamma_n = -1;
    }
    validate(s, gamma_given ? "contact.gamma_n" : "contact.en");
    return s;
  }

 private:
  std::string where_;
  std::map<std::string, toml::source_position, std::less<>> given_;  //!< key path -> its position
  std::map<std::string, std::string, std::less<>> overridden_;       //!< key path -> the override's where

  //! Sets root[key] (a dotted path; tables created as needed) to the override's value: a TOML
  //! value, or the text itself as a string when it is not one (so run.method=deform works).
  void apply(toml::table& root, const SceneOverride& o) {
    if (o.key.empty() || o.key.front() == '.' || o.key.back() == '.' || o.key.find("..") != std::string::npos)
      throw DataError("not a key path (section.key): \"" + o.key + "\"", o.where);
    toml::table* t = &root;
    size_t from = 0;
    for (size_t dot = o.key.find('.'); dot != std::string::npos; dot = o.key.find('.', from)) {
      const std::string part = o.key.substr(from, dot - from);
      auto it = t->emplace<toml::table>(part).first;
      t = it->second.as_table();
      if (!t) throw DataError(o.key.substr(0, dot) + " is not a table", o.where);
      from = dot + 1;
    }
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + o.value);
    } catch (const toml::parse_error&) {
      parsed.insert_or_assign("v", o.value);
    }
    if (parsed.size() != 1) parsed = toml::table{{"v", o.value}};
    t->insert_or_assign(o.key.substr(from), std::move(*parsed.get("v")));
    overridden_[o.key] = o.where;
  }

  std::string at(const toml::source_position& p) const {
    if (p.line == 0) return where_;
    return where_ + ":" + std::to_string(p.line) + ":" + std::to_string(p.column);
  }
  std::string at(std::string_view path) const {
    if (auto o = overridden_.find(path); o != overridden_.end()) return o->second;
    auto it = given_.find(path);
    return it == given_.end() ? where_ : at(it->second);
  }
  [[noreturn]] void fail(const std::string& what, std::string_view path) const {
    throw DataError(what, at(path));
  }
  //! "path = value", marked when the value is the default (the file does not give the key).
  std::string is(std::string_view path, double v) const {
    return std::string(path) + " = " + shortest(v) + (given_.count(path) ? "" : " (the default)");
  }

  void read_table(const toml::node& n, const std::string& prefix, std::initializer_list<Entry> entries) {
    const toml::table* t = n.as_table();
    if (!t) fail(prefix + " must be a table (got " + type_name(n.type()) + ")", prefix);
    // File order, so the first error reported is the first one in the file.
    std::vector<std::pair<const toml::key*, const toml::node*>> items;
    for (auto&& [k, v] : *t) items.emplace_back(&k, &v);
    std::sort(items.begin(), items.end(), [](auto& a, auto& b) {
      const auto &pa = a.first->source().begin, &pb = b.first->source().begin;
      return std::pair(pa.line, pa.column) < std::pair(pb.line, pb.column);
    });
    for (const auto& item : items) {
      const toml::key* k = item.first;
      const toml::node* v = item.second;
      const std::string path = prefix.empty() ? std::string(k->str()) : prefix + "." + std::string(k->str());
      given_[path] = k->source().begin.line ? k->source().begin : v->source().begin;
      auto e =
          std::find_if(entries.begin(), entries.end(), [&](const Entry& x) { return x.key == k->str(); });
      if (e == entries.end()) {
        std::string known;
        for (const Entry& x : entries) known += (known.empty() ? "" : ", ") + std::string(x.key);
        fail("unknown key \"" + path + "\" (" + (prefix.empty() ? "top level" : prefix) + " takes " + known +
                 ")",
             path);
      }
      e->read(*v, path);
    }
  }

  double number(const toml::node& n, const std::string& path) const {
    double v = 0;
    if (auto f = n.as_floating_point())
      v = f->get();
    else if (auto i = n.as_integer())
      v = static_cast<double>(i->get());
    else
      fail(path + " must be a number (got " + type_name(n.type()) + ")", path);
    if (!std::isfinite(v)) fail(path + " must be finite (got " + shortest(v) + ")", path);
    return v;
  }
  std::function<void(const toml::node&, const std::string&)> number_into(double& field) {
    return [this, &field](const toml::node& n, const std::string& p) { field = number(n, p); };
  }

  //! An integer; a float that is a whole number (1e5) is accepted too.
  int64_t integer(const toml::node& n, const std::string& path) const {
    if (auto i = n.as_integer()) return i->get();
    if (auto f = n.as_floating_point()) {
      const double v = f->get();
      if (std::isfinite(v) && v == std::floor(v) && std::abs(v) <= 9007199254740992.0)
        return static_cast<int64_t>(v);
      fail(path + " must be an integer (got " + shortest(v) + ")", path);
    }
    fail(path + " must be an integer (got " + type_name(n.type()) + ")", path);
  }

  uint64_t seed(const toml::node& n, const std::string& path) const {
    const int64_t v = integer(n, path);
    if (v < 0) fail(path + " = " + std::to_string(v) + ": it must be >= 0", path);
    return static_cast<uint64_t>(v);
  }

  bool boolean(const toml::node& n, const std::string& path) const {
    if (auto b = n.as_boolean()) return b->get();
    fail(path + " must be true or false (got " + type_name(n.type()) + ")", path);
  }
  std::function<void(const toml::node&, const std::string&)> bool_into(bool& field) {
    return [this, &field](const toml::node& n, const std::string& p) { field = boolean(n, p); };
  }

  std::string string(const toml::node& n, const std::string& path) const {
    if (auto s = n.as_string()) return s->get();
    fail(path + " must be a string (got " + type_name(n.type()) + ")", path);
  }

  ShearMethod method(const toml::node& n, const std::string& path) const {
    const std::string m = string(n, path);
    if (m == "deform") return ShearMethod::deform;
    if (m == "lees-edwards") return ShearMethod::lees_edwards;
    fail(path + " = " + toml_string(m) + ": it must be \"deform\" or \"lees-edwards\"", path);
  }

  //! diameter = 1.0 (monodisperse) or diameter = { min = 0.9, max = 1.1 } (uniform).
  void diameter(const toml::node& n, const std::string& path, Scene& s) {
    if (n.is_number()) {
      s.d_min = s.d_max = number(n, path);
      return;
    }
    if (!n.is_table())
      fail(path + " must be a number or a table { min = ..., max = ... } (got " + type_name(n.type()) + ")",
           path);
    bool has_min = false, has_max = false;
    read_table(n, path,
               {{"min",
                 [&](auto& vn, auto& vp) {
                   s.d_min = number(vn, vp);
                   has_min = true;
                 }},
                {"max", [&](auto& vn, auto& vp) {
                   s.d_max = number(vn, vp);
                   has_max = true;
                 }}});
    if (!has_min || !has_max)
      fail(path + " needs both min and max (or a single number for a monodisperse packing)", path);
  }

  void validate(const Scene& s, std::string_view damping_key) const {
    if (s.name.empty()) fail("name must not be empty", "name");

    // [particles]
    const std::string dkey =
        given_.count("particles.diameter.min") ? "particles.diameter.min" : "particles.diameter";
    if (!(s.d_min > 0)) fail(is(dkey, s.d_min) + ": diameters must be > 0", dkey);
    if (!(s.d_min <= s.d_max))
      fail("particles.diameter: min = " + shortest(s.d_min) + " is above max = " + shortest(s.d_max), dkey);
    if (!(s.density > 0)) fail(is("particles.density", s.density) + ": it must be > 0", "particles.density");
    if (!(s.phi > 0)) fail(is("particles.phi", s.phi) + ": the solid fraction must be > 0", "particles.phi");
    if (s.phi > kPhiRcp)
      fail(is("particles.phi", s.phi) +
               " is above random close packing (0.64): disordered spheres cannot be that dense",
           "particles.phi");
    if (s.phi > kPhiGrowthMax)
      fail(is("particles.phi", s.phi) +
               " is above 0.61, the densest state the generator's overlap removal is tested at; "
               "lower phi",
           "particles.phi");

    // [box] and the neighbour cells: at the largest tilt (|xz| = L/2) the narrowest width of the
    // cell is L/sqrt(1.25) = 0.894 L, which must hold three cells of side d_max + skin.
    if (!(s.L > 0)) fail(is("box.L", s.L) + ": the box edge must be > 0", "box.L");
    if (!(s.skin > 0)) fail(is("run.skin", s.skin) + ": the neighbour-list skin must be > 0", "run.skin");
    const double L_min = 4 * (s.d_max + s.skin);
    if (s.L < L_min)
      fail(is("box.L", s.L) + " is too small: it must be at least 4 (d_max + skin) = " + approx(L_min) +
               " so that the sheared cell holds three neighbour cells across at its largest tilt",
           "box.L");

    // [contact]
    if (!(s.kn > 0)) fail(is("contact.kn", s.kn) + ": the normal stiffness must be > 0", "contact.kn");
    if (!(s.kt_over_kn >= 0))
      fail(is("contact.kt_over_kn", s.kt_over_kn) + ": it must be >= 0", "contact.kt_over_kn");
    if (s.gamma_n < 0 && !(s.en > 0 && s.en <= 1))
      fail(is("contact.en", s.en) + ": the restitution must be in (0, 1]", "contact.en");
    if (!(s.mu >= 0)) fail(is("contact.mu", s.mu) + ": the friction coefficient must be >= 0", "contact.mu");

    // [run]: the time step resolves the shortest collision, that of two grains of d_min.
    const double gamma = s.damping();
    const double w0sq = omega0_sq(s, s.d_min);
    const double wd2 = w0sq - gamma * gamma / 4;
    if (!(wd2 > 0))
      fail(std::string(damping_key) + ": gamma_n = " + approx(gamma) + " overdamps two grains of d_min = " +
               shortest(s.d_min) + " (it must be below 2 sqrt(kn/m_eff) = " + approx(2 * std::sqrt(w0sq)) +
               "): they would not bounce",
           damping_key);
    const double t_c = kPi / std::sqrt(wd2);
    if (!(s.dt > 0)) fail(is("run.dt", s.dt) + ": the time step must be > 0", "run.dt");
    if (s.dt > t_c / 10)
      fail(is("run.dt", s.dt) + " is above t_c/10 = " + approx(t_c / 10) +
               ", where t_c = pi/sqrt(kn/m_eff - " + "gamma_n^2/4) = " + approx(t_c) +
               " is the collision time of two grains of d_min = " + shortest(s.d_min) +
               "; use dt <= " + approx(t_c / 10),
           "run.dt");
    if (!(s.shear_rate > 0))
      fail(is("run.shear_rate", s.shear_rate) + ": it must be > 0 (the run length is given in strain)",
           "run.shear_rate");
    const double box_step = s.shear_rate * s.L * s.dt;
    if (box_step > 0.1 * s.skin)
      fail(is("run.shear_rate", s.shear_rate) +
               " moves the top of the box by shear_rate L dt = " + approx(box_step) +
               " per step, more than a tenth of the skin (" + approx(0.1 * s.skin) + "); lower it or dt",
           "run.shear_rate");
    if (!(s.prep_strain >= 0))
      fail(is("run.prep_strain", s.prep_strain) + ": it must be >= 0", "run.prep_strain");
    if (!(s.prod_strain > 0))
      fail(is("run.prod_strain", s.prod_strain) + ": it must be > 0", "run.prod_strain");
    const double steps = (s.prep_strain + s.prod_strain) / (s.shear_rate * s.dt);
    if (!(steps <= kMaxSteps))
      fail("run: prep_strain + prod_strain = " + shortest(s.prep_strain + s.prod_strain) +
               " at shear_rate dt = " + approx(s.shear_rate * s.dt) + " is " + approx(steps) +
               " steps, more than 1e15",
           "run.prod_strain");
    if (s.snapshot_every < 1)
      fail("run.snapshot_every = " + std::to_string(s.snapshot_every) + ": it must be >= 1",
           "run.snapshot_every");
    if (s.checkpoint_every < 0)
      fail("run.checkpoint_every = " + std::to_string(s.checkpoint_every) +
               ": it must be >= 0 (0: only on signals)",
           "run.checkpoint_every");
  }
};

}  // namespace

double Scene::damping() const {
  if (gamma_n >= 0) return gamma_n;
  if (en >= 1) return 0;
  const double a = -std::log(en);
  return 2 * std::sqrt(omega0_sq(*this, 1.0)) * a / std::sqrt(kPi * kPi + a * a);
}

Scene parse_scene(const std::string& toml_text, const std::string& where,
                  const std::vector<SceneOverride>& overrides) {
  return Parser(where).parse(toml_text, overrides);
}

Scene load_scene(const std::string& path, const std::vector<SceneOverride>& overrides) {
  std::string text;
  if (path == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
    if (std::cin.bad()) throw DataError("cannot read the scene from stdin", "-");
    return parse_scene(text, "stdin", overrides);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(std::string("cannot open the scene file: ") + std::strerror(errno), path);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw DataError("cannot read the scene file", path);
  return parse_scene(ss.str(), path, overrides);
}

std::string to_toml(const Scene& s) {
  std::string o;
  auto line = [&o](std::string_view key, const std::string& value, std::string_view comment = {}) {
    o.append(key).append(" = ").append(value);
    if (!comment.empty()) o.append("  # ").append(comment);
    o += '\n';
  };
  auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  o += "# grantraj scene, canonical form (docs/scenes.md); units: d, m, tau = sqrt(m/kn)\n";
  line("name", toml_string(s.name));
  o += "\n[box]\n";
  line("L", toml_float(s.L), "cubic box edge (d)");
  o += "\n[particles]\n";
  line("phi", toml_float(s.phi), "solid fraction");
  if (s.monodisperse())
    line("diameter", toml_float(s.d_min), "monodisperse (d)");
  else
    line("diameter", "{ min = " + toml_float(s.d_min) + ", max = " + toml_float(s.d_max) + " }",
         "uniform (d)");
  line("density", toml_float(s.density), "m/d^3");
  o += "\n[contact]\n";
  line("kn", toml_float(s.kn), "m/tau^2");
  line("kt_over_kn", toml_float(s.kt_over_kn));
  if (s.gamma_n >= 0)
    line("gamma_n", toml_float(s.gamma_n),
         "1/tau; en = " + approx(s.en) + " for a head-on pair of unit grains");
  else
    line("en", toml_float(s.en), "derived gamma_n = " + approx(s.damping()) + " (1/tau)");
  line("mu", toml_float(s.mu));
  o += "\n[run]\n";
  line("dt", toml_float(s.dt), "tau");
  line("shear_rate", toml_float(s.shear_rate), "1/tau");
  line("method", s.method == ShearMethod::deform ? "\"deform\"" : "\"lees-edwards\"");
  line("prep_strain", toml_float(s.prep_strain));
  line("prod_strain", toml_float(s.prod_strain));
  line("snapshot_every", std::to_string(s.snapshot_every), "steps");
  line("checkpoint_every", std::to_string(s.checkpoint_every), "steps");
  line("skin", toml_float(s.skin), "d");
  line("seed", std::to_string(s.seed));
  o += "\n[record]\n";
  line("velocity", flag(s.record_velocity));
  line("angular_velocity", flag(s.record_angular_velocity));
  line("force", flag(s.record_force));
  line("contacts", flag(s.record_contacts));
  line("stress", flag(s.record_stress));
  line("nonaffine", flag(s.record_nonaffine));
  if (s.record_energy_balance) line("energy_balance", flag(true));  // written only when on: the hash of other scenes is unchanged
  return o;
}

std::string scene_hash(const Scene& s) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : to_toml(s)) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  std::array<char, 17> buf{};
  std::snprintf(buf.data(), buf.size(), "%016llx", static_cast<unsigned long long>(h));
  return buf.data();
}

}  // namespace grantraj::gen
