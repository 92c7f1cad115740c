// Test support: writes LAMMPS-format text dumps of synthetic frames, and imports them
// into an in-memory HDF5 file, so importer tests need no files.
#pragma once
#include <hdf5.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "grantraj/box.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/lammps_import.hpp"

namespace synth {

struct Atom {
  int64_t id = 1;
  int type = 1;
  std::array<double, 3> x{};  //!< as it is to be written (wrapped, or unwrapped for xu)
  std::array<int, 3> image{};
  std::array<double, 3> v{};
};

struct Frame {
  int64_t step = 0;
  grantraj::Box box;
  std::vector<Atom> atoms;
  double time = -1;  //!< >= 0: write ITEM: TIME
};

enum class Form { wrapped, unwrapped, scaled };

inline std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

//! `columns` names the ATOMS columns; the writer knows id type x y z xu yu zu xs ys zs ix iy iz vx vy vz.
inline std::string write_dump(const std::vector<Frame>& frames, const std::vector<std::string>& columns,
                              bool general_box = false) {
  std::string s;
  for (const Frame& f : frames) {
    if (f.time >= 0) s += "ITEM: TIME\n" + fmt(f.time) + "\n";
    s += "ITEM: TIMESTEP\n" + std::to_string(f.step) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(f.atoms.size()) + "\n";
    const grantraj::Box& b = f.box;
    if (general_box) {
      s += "ITEM: BOX BOUNDS abc origin pp pp pp\n";
      for (int r = 0; r < 3; ++r)
        s += fmt(b.edges(r, 0)) + " " + fmt(b.edges(r, 1)) + " " + fmt(b.edges(r, 2)) + " " + fmt(b.origin[r]) + "\n";
    } else if (b.xy() != 0 || b.xz() != 0 || b.yz() != 0) {
      const auto bb = b.bounding_box();
      s += "ITEM: BOX BOUNDS xy xz yz pp pp pp\n";
      s += fmt(bb[0]) + " " + fmt(bb[1]) + " " + fmt(b.xy()) + "\n";
      s += fmt(bb[2]) + " " + fmt(bb[3]) + " " + fmt(b.xz()) + "\n";
      s += fmt(bb[4]) + " " + fmt(bb[5]) + " " + fmt(b.yz()) + "\n";
    } else {
      s += "ITEM: BOX BOUNDS pp pp pp\n";
      for (int r = 0; r < 3; ++r) s += fmt(b.origin[r]) + " " + fmt(b.origin[r] + b.edges(r, r)) + "\n";
    }
    s += "ITEM: ATOMS";
    for (const auto& c : columns) s += " " + c;
    s += "\n";
    for (const Atom& a : f.atoms) {
      const Eigen::Vector3d sc = b.to_fractional(Eigen::Vector3d(a.x[0], a.x[1], a.x[2]));
      for (size_t c = 0; c < columns.size(); ++c) {
        const std::string& n = columns[c];
        if (c) s += " ";
        if (n == "id") s += std::to_string(a.id);
        else if (n == "type") s += std::to_string(a.type);
        else if (n == "x" || n == "xu") s += fmt(a.x[0]);
        else if (n == "y" || n == "yu") s += fmt(a.x[1]);
        else if (n == "z" || n == "zu") s += fmt(a.x[2]);
        else if (n == "xs") s += fmt(sc[0]);
        else if (n == "ys") s += fmt(sc[1]);
        else if (n == "zs") s += fmt(sc[2]);
        else if (n == "ix") s += std::to_string(a.image[0]);
        else if (n == "iy") s += std::to_string(a.image[1]);
        else if (n == "iz") s += std::to_string(a.image[2]);
        else if (n == "vx") s += fmt(a.v[0]);
        else if (n == "vy") s += fmt(a.v[1]);
        else if (n == "vz") s += fmt(a.v[2]);
        else s += "0";
      }
      s += "\n";
    }
  }
  return s;
}

//! An in-memory HDF5 file (core driver, nothing on disk).
inline hid_t memory_file() {
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 20, 0);
  static int counter = 0;
  const std::string name = "synthetic-" + std::to_string(counter++) + ".h5";
  hid_t f = H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  return f;
}

struct Imported {
  hid_t file = -1;
  grantraj::ImportReport report;
  Imported() = default;
  Imported(const Imported&) = delete;
  Imported& operator=(const Imported&) = delete;
  Imported(Imported&& o) noexcept : file(o.file), report(std::move(o.report)) { o.file = -1; }
  ~Imported() {
    if (file >= 0) H5Fclose(file);
  }
};

inline Imported import_text(const std::string& text, const grantraj::ImportOptions& opt = {}) {
  Imported r;
  r.file = memory_file();
  grantraj::io::DumpReader reader(grantraj::io::LineReader(grantraj::io::memory_byte_source(text), "synthetic.dump"));
  r.report = grantraj::import_lammps(reader, r.file, opt);
  return r;
}

}  // namespace synth
