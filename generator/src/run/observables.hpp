// Per-frame observables: one table of columns (name, unit, width, description, when
// recorded, how measured), so that adding one is one entry and no name is matched per
// frame. In the finished file each is an H5MD element /observables/NAME; in the
// in-progress file and in checkpoints, a dataset of /observables/generator.
#pragma once
#include <hdf5.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "grantraj/generator/energy_balance.hpp"
#include "grantraj/generator/forces.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen::run {

//! What a frame's columns are measured from: the state, the contact sums of the step's
//! force evaluation, and the sums over grains (taken once per frame).
struct FrameSums {
  FrameSums(const System& s, const ContactTally& t, double shear_rate, const Scene& sc,
            const EnergyBalance* energy = nullptr);
  const System& s;
  const ContactTally& t;
  const EnergyBalance* energy;          //!< the engine's balance (record.energy_balance)
  double rate, kn, density;             //!< the imposed shear rate, k_n and the grains' density
  double d = 0;                         //!< mean diameter
  std::array<double, 9> pk{};           //!< sum m dv (x) dv / V, dv = v - shear_rate (z - zlo) x
  std::array<double, 9> pv{};           //!< the virial tensor / V
  double ke = 0, ke_lab = 0, erot = 0;  //!< sums of m |dv|^2, m |v|^2, I |omega|^2
};

struct ObservableColumn {
  const char* name;
  const char* unit;
  hsize_t width;  //!< 1, or 9 for a [3][3] tensor
  const char* description;
  bool (*recorded)(const Scene&);
  void (*measure)(const FrameSums&, double* out);  //!< writes `width` values
};

//! One frame's values: the recorded columns', concatenated.
struct Row {
  int64_t step = 0;
  std::vector<double> values;
};

//! The recorded columns and their values so far, one row per frame.
class Observables {
 public:
  explicit Observables(const Scene& sc);
  //! `sc` must outlive the table (the regime columns read k_n and the density from it).
  const std::vector<const ObservableColumn*>& columns() const { return cols_; }
  size_t rows() const { return step_.size(); }
  const std::vector<int64_t>& steps() const { return step_; }
  Row measure(const System& s, const ContactTally& t, double shear_rate, const EnergyBalance* energy = nullptr) const;
  Row row(size_t k) const;
  void add(const Row& r);
  //! As fixed datasets in `loc` (checkpoints), and read back expecting `rows` rows.
  void write(hid_t loc) const;
  void read(hid_t loc, size_t rows, const std::string& where);
  //! As H5MD elements /observables/NAME/{step, time, value} (what readers such as
  //! MDAnalysis expect); the first holds step and time, the others hard-link to them.
  void write_elements(hid_t file) const;
  //! Reads back what write_elements wrote (a finished run extended), expecting `rows` rows.
  void read_elements(hid_t file, size_t rows, const std::string& where);

 private:
  const Scene& sc_;
  std::vector<const ObservableColumn*> cols_;  // the first is time
  std::vector<int64_t> step_;
  std::vector<std::vector<double>> values_;  // per column, rows x width
};

//! The dimensions of one row of a column ({} or {3, 3}).
std::vector<hsize_t> row_dims(const ObservableColumn& c);

}  // namespace grantraj::gen::run
