#include "grantraj/io/lammps_dump_writer.hpp"

#include <algorithm>
#include <charconv>

namespace grantraj::io {

namespace {
void put(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void put(std::string& out, int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void line(std::string& out, std::initializer_list<double> values) {
  bool first = true;
  for (double v : values) {
    if (!first) out += ' ';
    put(out, v);
    first = false;
  }
  out += '\n';
}

void append_box(std::string& out, const Box& box) {
  const Eigen::Vector3d& o = box.origin;
  if (!box.is_restricted()) {
    out += "ITEM: BOX BOUNDS abc origin pp pp pp\n";
    for (int r = 0; r < 3; ++r) line(out, {box.edges(r, 0), box.edges(r, 1), box.edges(r, 2), o[r]});
    return;
  }
  // LAMMPS writes the bounding box of the tilted cell (Domain::set_global_box).
  const double xy = box.xy(), xz = box.xz(), yz = box.yz();
  const double xlo = o.x(), xhi = o.x() + box.lx(), ylo = o.y(), yhi = o.y() + box.edges(1, 1);
  out += "ITEM: BOX BOUNDS xy xz yz pp pp pp\n";
  line(out, {xlo + std::min({0.0, xy, xz, xy + xz}), xhi + std::max({0.0, xy, xz, xy + xz}), xy});
  line(out, {ylo + std::min(0.0, yz), yhi + std::max(0.0, yz), xz});
  line(out, {o.z(), o.z() + box.edges(2, 2), yz});
}
}  // namespace

void append_dump_frame(std::string& out, int64_t step, std::optional<double> time, const Box& box, size_t n,
                       const std::vector<DumpColumn>& columns) {
  if (time) {
    out += "ITEM: TIME\n";
    put(out, *time);
    out += '\n';
  }
  out += "ITEM: TIMESTEP\n";
  put(out, step);
  out += "\nITEM: NUMBER OF ATOMS\n";
  put(out, static_cast<int64_t>(n));
  out += '\n';
  append_box(out, box);
  out += "ITEM: ATOMS";
  for (const auto& c : columns) out += ' ' + c.name;
  out += '\n';
  for (size_t a = 0; a < n; ++a) {
    bool first = true;
    for (const auto& c : columns) {
      if (!first) out += ' ';
      first = false;
      const size_t at = a * c.stride + c.offset;
      if (c.f) put(out, c.f[at]);
      else if (c.i) put(out, static_cast<int64_t>(c.i[at]));
      else put(out, c.l[at]);
    }
    out += '\n';
  }
}

}  // namespace grantraj::io
