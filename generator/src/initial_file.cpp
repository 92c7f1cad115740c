#include "grantraj/generator/initial_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>

#include "grantraj/error.hpp"
#include "grantraj/io/byte_source.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/io/lammps_dump.hpp"
#include "grantraj/steinhardt.hpp"
#include "grantraj/generator/cell_math.hpp"

namespace grantraj::gen {
namespace {

// What a file gives, in id order; empty vectors where it has nothing.
struct Grains {
  Box box;
  std::vector<double> x, v, omega, diameter, mass;
  std::vector<int32_t> image;
  std::string where;  // file and frame, for messages
};

size_t resolve_frame(int64_t frame, size_t frames, const std::string& path) {
  const int64_t k = frame < 0 ? static_cast<int64_t>(frames) + frame : frame;
  if (k < 0 || k >= static_cast<int64_t>(frames))
    throw DataError("--frame " + std::to_string(frame) + ": the file has " + std::to_string(frames) + " frames",
                    path);
  return static_cast<size_t>(k);
}

Grains read_document(const InitialSource& src) {
  const io::InputDocument doc = io::InputDocument::open(src.path);
  const io::TrajectoryReader tr(doc.file(), src.path);
  const size_t k = resolve_frame(src.frame, tr.frames(), src.path);
  Frame f = tr.frame(k);
  Grains g;
  g.where = src.path + " frame " + std::to_string(k);
  g.box = f.box;
  g.x = std::move(f.position);
  g.image = std::move(f.image);
  g.v = std::move(f.velocity);
  g.omega = std::move(f.angular_velocity);
  g.diameter = tr.properties().diameter;
  g.mass = tr.properties().mass;
  if (g.diameter.empty()) throw DataError("the document records no diameters", src.path);
  return g;
}

int column(const io::DumpHeader& h, const std::string& name) {
  const auto it = std::find(h.columns.begin(), h.columns.end(), name);
  return it == h.columns.end() ? -1 : static_cast<int>(it - h.columns.begin());
}

// The columns of one group ("x", "y", "z"), all or none; appended to select.
bool take(const io::DumpHeader& h, std::vector<std::string> names, std::vector<int>& select,
          std::vector<bool>& integral, bool whole, const std::string& where) {
  std::vector<int> c;
  for (const std::string& n : names) c.push_back(column(h, n));
  const auto found = std::count_if(c.begin(), c.end(), [](int i) { return i >= 0; });
  if (found == 0) return false;
  if (found < static_cast<long>(c.size()))
    throw DataError("the dump has some of the columns " + names[0] + " ... " + names.back() + " but not all", where);
  for (int i : c) {
    select.push_back(i);
    integral.push_back(whole);
  }
  return true;
}

Grains read_dump(const InitialSource& src) {
  io::DumpReader reader(io::LineReader(io::open_byte_source(src.path, false), src.path));
  if (src.frame < -1) throw DataError("--frame of a dump: 0, 1, ... or -1 (the last)", src.path);
  io::DumpHeader h, chosen;
  io::AtomLines lines, kept;
  bool any = false;
  while (reader.next_header(h)) {
    reader.read_atom_lines(h, lines);
    if (src.frame < 0 || static_cast<int64_t>(h.index) == src.frame) {
      chosen = h;
      std::swap(kept, lines);
      any = true;
      if (src.frame >= 0) break;
    }
  }
  if (!any) throw DataError("--frame " + std::to_string(src.frame) + ": the dump has fewer frames", src.path);
  const std::string where = src.path + " " + chosen.where();
  std::vector<int> sel;
  std::vector<bool> integral;
  if (!take(chosen, {"id"}, sel, integral, true, where)) throw DataError("the dump has no id column", where);
  if (!take(chosen, {"x", "y", "z"}, sel, integral, false, where))
    throw DataError("the dump has no x y z columns (wrapped positions)", where);
  const bool radius = take(chosen, {"radius"}, sel, integral, false, where);
  if (!radius && !take(chosen, {"diameter"}, sel, integral, false, where))
    throw DataError("the dump has neither radius nor diameter", where);
  const bool img = take(chosen, {"ix", "iy", "iz"}, sel, integral, true, where);
  const bool mass = take(chosen, {"mass"}, sel, integral, false, where);
  const bool vel = take(chosen, {"vx", "vy", "vz"}, sel, integral, false, where);
  const bool om = take(chosen, {"omegax", "omegay", "omegaz"}, sel, integral, false, where);
  std::vector<double> a;
  io::parse_atom_lines(chosen, kept, sel, integral, a);
  const size_t n = chosen.atoms, w = sel.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t p, size_t q) { return a[p * w] < a[q * w]; });
  for (size_t r = 1; r < n; ++r)
    if (a[order[r] * w] == a[order[r - 1] * w]) throw DataError("two atoms have id " + std::to_string(static_cast<int64_t>(a[order[r] * w])), where);
  Grains g;
  g.where = where;
  g.box = chosen.box;
  auto fill = [&](std::vector<double>& out, size_t col, int width) {
    out.resize(n * width);
    for (size_t r = 0; r < n; ++r)
      for (int c = 0; c < width; ++c) out[r * width + c] = a[order[r] * w + col + c];
  };
  size_t col = 1;
  fill(g.x, col, 3), col += 3;
  fill(g.diameter, col, 1), col += 1;
  if (radius)
    for (double& d : g.diameter) d *= 2;
  if (img) {
    std::vector<double> im;
    fill(im, col, 3), col += 3;
    g.image.assign(im.begin(), im.end());
  }
  if (mass) fill(g.mass, col, 1), col += 1;
  if (vel) fill(g.v, col, 3), col += 3;
  if (om) fill(g.omega, col, 3), col += 3;
  return g;
}

// A LAMMPS data file of atom_style sphere: the header's counts and box, the Atoms section
// (id type diameter density x y z [ix iy iz]) and Velocities (id vx vy vz wx wy wz).
Grains read_data(const InitialSource& src) {
  std::ifstream in(src.path);
  if (!in) throw DataError("cannot open", src.path);
  std::string line;
  uint64_t no = 1;
  std::getline(in, line);  // the title
  size_t n = 0;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, xy = 0, xz = 0, yz = 0;
  std::map<int64_t, std::vector<double>> atoms, vels;
  std::string section;
  auto at = [&] { return src.path + ":" + std::to_string(no); };
  while (std::getline(in, line)) {
    ++no;
    const std::string body = line.substr(0, line.find('#'));
    std::istringstream ls(body);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    if (tok.size() == 1 && std::isalpha(static_cast<unsigned char>(tok[0][0]))) {  // a section keyword
      section = tok[0];
      const size_t hash = line.find('#');
      if (section == "Atoms" && hash != std::string::npos && line.find("sphere", hash) == std::string::npos)
        throw DataError("the Atoms section is not atom_style sphere (" + line.substr(hash) + ")", at());
      continue;
    }
    std::vector<double> val;
    for (const std::string& t : tok) {
      char* end = nullptr;
      const double d = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0') { val.clear(); break; }
      val.push_back(d);
    }
    if (section.empty()) {  // the header
      if (tok.size() >= 2 && tok.back() == "atoms") n = static_cast<size_t>(std::stoll(tok[0]));
      for (int k = 0; k < 3; ++k)
        if (tok.size() == 4 && tok[2] == std::string(1, "xyz"[k]) + "lo") lo[k] = std::stod(tok[0]), hi[k] = std::stod(tok[1]);
      if (tok.size() == 6 && tok[3] == "xy") xy = std::stod(tok[0]), xz = std::stod(tok[1]), yz = std::stod(tok[2]);
      continue;
    }
    if (section != "Atoms" && section != "Velocities") continue;  // Masses, ...: not needed
    if (val.empty()) throw DataError("not a number in the " + section + " section", at());
    const size_t want = section == "Atoms" ? 7 : 7;
    if (val.size() != want && !(section == "Atoms" && val.size() == 10))
      throw DataError(section + " line has " + std::to_string(val.size()) + " columns; atom_style sphere has " +
                          (section == "Atoms" ? "7 (id type diameter density x y z) or 10 (+ ix iy iz)" : "7 (id vx vy vz wx wy wz)"),
                      at());
    auto& table = section == "Atoms" ? atoms : vels;
    if (!table.emplace(static_cast<int64_t>(val[0]), val).second)
      throw DataError("atom id " + std::to_string(static_cast<int64_t>(val[0])) + " twice in " + section, at());
  }
  if (n == 0 || atoms.size() != n)
    throw DataError("the header says " + std::to_string(n) + " atoms, the Atoms section has " + std::to_string(atoms.size()), src.path);
  if (!vels.empty() && vels.size() != n) throw DataError("the Velocities section does not list every atom", src.path);
  Grains g;
  g.where = src.path;
  g.box = Box::from_lammps(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], xy, xz, yz);
  for (const auto& [id, a] : atoms) {
    g.diameter.push_back(a[2]);
    // As LAMMPS read_data computes rmass for atom_style sphere, so both codes agree.
    const double r = 0.5 * a[2];
    g.mass.push_back(4.0 * std::numbers::pi / 3.0 * r * r * r * a[3]);
    for (int k = 0; k < 3; ++k) g.x.push_back(a[4 + k]);
    if (a.size() == 10)
      for (int k = 0; k < 3; ++k) g.image.push_back(static_cast<int32_t>(a[7 + k]));
    if (!vels.empty()) {
      const auto it = vels.find(id);
      if (it == vels.end()) throw DataError("atom " + std::to_string(id) + " has no velocity", src.path);
      for (int k = 0; k < 3; ++k) g.v.push_back(it->second[1 + k]);
      for (int k = 0; k < 3; ++k) g.omega.push_back(it->second[4 + k]);
    }
  }
  if (g.image.size() != 3 * g.x.size() / 3 && !g.image.empty()) g.image.clear();
  return g;
}

std::string kind_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError("cannot open", path);
  char head[8] = {};
  in.read(head, 8);
  if (std::string(head, 8) == std::string("\x89HDF\r\n\x1a\n", 8)) return "grantraj document";
  if (static_cast<unsigned char>(head[0]) == 0x1f && static_cast<unsigned char>(head[1]) == 0x8b) return "LAMMPS dump";
  in.seekg(0);
  std::string first;
  while (std::getline(in, first) && first.find_first_not_of(" \t\r") == std::string::npos) {
  }
  return first.rfind("ITEM:", 0) == 0 ? "LAMMPS dump" : "LAMMPS data file";
}

void check_box(const Box& b, const Scene& sc, const std::string& where) {
  const double L = sc.L, tol = 1e-9 * L;
  char buf[320];
  if (std::fabs(b.xy()) > tol || std::fabs(b.yz()) > tol)
    throw DataError("the box has an xy or yz tilt; the generator shears in xz only", where);
  if (std::fabs(b.lx() - L) > tol || std::fabs(b.ly() - L) > tol || std::fabs(b.lz() - L) > tol) {
    std::snprintf(buf, sizeof buf, "the box is %.17g x %.17g x %.17g, the scene's box.L = %.17g: the box must be cubic "
                  "and box.L its edge (--set box.L=%.17g)", b.lx(), b.ly(), b.lz(), L, b.lx());
    throw DataError(buf, where);
  }
  if (std::fabs(b.xz()) > 0.5 * b.lx() + tol) {
    std::snprintf(buf, sizeof buf, "the tilt xz = %.17g is beyond L/2 = %.17g (LAMMPS would have flipped it)", b.xz(), 0.5 * L);
    throw DataError(buf, where);
  }
  if (sc.method == ShearMethod::lees_edwards && b.xz() != 0)
    throw DataError("a tilted box needs run.method = \"deform\" (Lees-Edwards starts untilted)", where);
}

// Into the cell, as a run's setup wraps (a z crossing shifts v_x by the tilt rate).
void wrap(System& s, double rate) {
  const HInv hi(s.cell);
  for (size_t i = 0; i < s.n; ++i) {
    double lam[3];
    hi.to_lamda(s.cell, &s.x[3 * i], lam);
    bool moved = false;
    for (int k = 0; k < 3; ++k) {
      const double shift = std::floor(lam[k]);
      if (shift == 0) continue;
      lam[k] = std::min(std::max(lam[k] - shift, 0.0), std::nextafter(1.0, 0.0));
      s.image[3 * i + k] += static_cast<int32_t>(shift);
      if (k == 2) s.v[3 * i] -= shift * rate * s.cell.L[2];
      moved = true;
    }
    if (moved) from_lamda(s.cell, lam, &s.x[3 * i]);  // grains inside keep their bits
  }
}

}  // namespace

InitialState read_initial_state(const InitialSource& src, const Scene& sc) {
  InitialState out;
  out.format = kind_of(src.path);
  Grains g = out.format == "grantraj document" ? read_document(src)
             : out.format == "LAMMPS dump"     ? read_dump(src)
                                               : read_data(src);
  check_box(g.box, sc, g.where);
  System& s = out.system;
  s.n = g.diameter.size();
  if (s.n == 0) throw DataError("no grains", g.where);
  for (int k = 0; k < 3; ++k) s.cell.lo[k] = g.box.origin[k], s.cell.L[k] = sc.L;
  s.cell.xz = g.box.xz();
  s.offset = s.cell.xz;
  s.x = std::move(g.x);
  s.image = g.image.empty() ? std::vector<int32_t>(3 * s.n, 0) : std::move(g.image);
  s.radius.resize(s.n);
  s.mass.resize(s.n);
  double d_lo = 1e300, d_hi = 0;
  for (size_t i = 0; i < s.n; ++i) {
    const double d = g.diameter[i];
    if (!(d > 0) || !std::isfinite(d)) throw DataError("grain " + std::to_string(i + 1) + " (in id order) has diameter " + std::to_string(d), g.where);
    s.radius[i] = 0.5 * d;
    const double r = s.radius[i];
    s.mass[i] = g.mass.empty() ? 4.0 * std::numbers::pi / 3.0 * r * r * r * sc.density : g.mass[i];
    if (!(s.mass[i] > 0) || !std::isfinite(s.mass[i])) throw DataError("grain " + std::to_string(i + 1) + " (in id order) has no positive mass", g.where);
    d_lo = std::min(d_lo, d), d_hi = std::max(d_hi, d);
  }
  for (double x : s.x)
    if (!std::isfinite(x)) throw DataError("a position is not finite", g.where);
  const bool has_v = !g.v.empty();
  s.v = has_v ? std::move(g.v) : std::vector<double>(3 * s.n, 0.0);
  s.omega = g.omega.empty() ? std::vector<double>(3 * s.n, 0.0) : std::move(g.omega);
  wrap(s, sc.shear_rate);
  if (!has_v) {
    Random rng(sc.seed);
    const std::vector<double> omega = s.omega;
    draw_velocities(sc, s, rng);
    s.omega = omega;
    out.warnings.push_back(g.where + " has no velocities: the packing's (stream profile plus noise, from run.seed)");
  }
  s.f.assign(3 * s.n, 0.0);
  s.torque.assign(3 * s.n, 0.0);

  double vol = 0;
  for (double r : s.radius) vol += 4.0 / 3 * std::numbers::pi * r * r * r;
  out.packing.phi = vol / s.cell.volume();
  out.packing.min_gap = smallest_gap(s);
  out.packing.q6 = packing_q6(s);
  // An overlap of half a diameter is where a run stops as blown up (run.hpp).
  if (out.packing.min_gap < -0.25) throw DataError("grains overlap by more than half a diameter", g.where);
  char buf[400];
  if (std::fabs(out.packing.phi - sc.phi) > 5e-4) {
    std::snprintf(buf, sizeof buf, "the grains fill phi = %.6g, the scene says particles.phi = %.6g: "
                  "/parameters/scene keeps the scene's, packing/phi and phi the grains'", out.packing.phi, sc.phi);
    out.warnings.push_back(buf);
  }
  if (d_lo < sc.d_min * (1 - 1e-9) || d_hi > sc.d_max * (1 + 1e-9)) {
    std::snprintf(buf, sizeof buf, "diameters %.6g-%.6g lie outside the scene's particles.diameter %.6g-%.6g, which "
                  "the time-step check (t_c/10 at d_min) assumed", d_lo, d_hi, sc.d_min, sc.d_max);
    out.warnings.push_back(buf);
  }
  return out;
}

}  // namespace grantraj::gen
