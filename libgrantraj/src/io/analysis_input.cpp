#include "grantraj/io/analysis_input.hpp"

#include "grantraj/parallel/comm.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string_view>
#include <tuple>

#include "grantraj/error.hpp"
#include "grantraj/region.hpp"
#include "grantraj/shear_flow.hpp"

namespace grantraj::io {

std::pair<size_t, size_t> parse_frames(const std::string& s, size_t total) {
  const auto bad = [&] {
    return UsageError("frame range wants A:B (0-based frame indices, B excluded, either may be left out), got '" +
                      s + "'");
  };
  const auto colon = s.find(':');
  if (colon == std::string::npos) throw bad();
  auto bound = [&](std::string_view part, size_t fallback) {
    if (part.empty()) return fallback;
    size_t v = 0;
    const auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (ec != std::errc() || p != part.data() + part.size()) throw bad();
    return v;
  };
  const std::string_view sv(s);
  return {bound(sv.substr(0, colon), 0), std::min(bound(sv.substr(colon + 1), total), total)};
}

double mean_diameter(const std::vector<double>& d) {
  if (d.empty()) return 1;
  double s = 0;
  for (double v : d) s += v;
  return s / static_cast<double>(d.size());
}

double mean_diameter_termwise(const std::vector<double>& d) {
  double s = 0;
  for (double v : d) s += v / static_cast<double>(d.size());
  return s;
}

double measured_shear_rate(hid_t file) {
  if (!h5::exists(file, kMeasuredShearRate)) return std::nan("");
  const std::vector<double> v = h5::read_dataset<double>(file, kMeasuredShearRate);
  return v.size() == 1 ? std::abs(v[0]) : std::nan("");
}

int region_axis(hid_t file, const std::array<bool, 3>& periodic) {
  if (h5::exists(file, "/analysis/unshear")) {
    h5::Handle g = h5::open_group(file, "/analysis/unshear");
    if (h5::has_attr(g, "gradient_axis")) {
      const std::string a = h5::read_attr_string(g, "gradient_axis");
      if (a.size() == 1 && a[0] >= 'x' && a[0] <= 'z') return a[0] - 'x';
      throw DataError("gradient_axis is '" + a + "', not x, y or z", "/analysis/unshear");
    }
  }
  const int wall = wall_normal(periodic);
  return wall >= 0 ? wall : 2;
}

void AnalysisInput::require_periodic(const std::string& why) const {
  for (size_t a = 0; a < 3; ++a)
    if (!tr_.periodic()[a])
      throw DataError(std::string(1, "xyz"[a]) + " is not periodic (walls: /particles/all/box@boundary \"none\"), and " +
                          why,
                      name());
}

AnalysisInput::AnalysisInput(const std::string& path)
    : doc_(InputDocument::open(path)), tr_(doc_.file(), doc_.name()) {}

namespace {

std::string describe(const FrameSelection& sel, size_t total) {
  std::string s = std::to_string(total) + " frames; range '" + sel.range + "'";
  if (sel.every != 1) s += ", every " + std::to_string(sel.every);
  if (sel.skip_strain > 0) {
    char buf[48];
    std::snprintf(buf, sizeof buf, ", |strain| from frame 0 >= %g", sel.skip_strain);
    s += buf;
  }
  return s;
}

}  // namespace

SelectedFrames AnalysisInput::select(const FrameSelection& sel) const {
  if (sel.every == 0) throw UsageError("every K-th frame wants K >= 1");
  SelectedFrames out;
  std::tie(out.first, out.last) = parse_frames(sel.range, tr_.frames());
  const std::vector<double>& strain = tr_.shear().strain;
  if (sel.skip_strain > 0 && !has_strain_history())
    throw DataError("a strain threshold needs the strain history (/particles/all/lees_edwards), and there is none",
                    name());
  for (size_t k = out.first; k < out.last; k += sel.every)
    if (sel.skip_strain <= 0 || std::abs(strain[k] - strain[0]) >= sel.skip_strain) out.index.push_back(k);
  if (out.index.empty())
    throw DataError("no frames left to analyse (" + describe(sel, tr_.frames()) + ")", name());
  return out;
}

double AnalysisInput::shear_rate(size_t k) const {
  const ShearHistory& sh = tr_.shear();
  if (k < sh.rate.size() && std::isfinite(sh.rate[k])) return sh.rate[k];
  return std::isfinite(sh.nominal_rate) ? sh.nominal_rate : 0.0;
}

void AnalysisInput::open_fluctuation() {
  const size_t n = tr_.particles();
  stored_ = h5::exists(doc_.file(), kFluctuationVelocity);
  if (stored_) {
    dv_set_ = h5::open_dataset(doc_.file(), kFluctuationVelocity);
    const auto dims = h5::shape(dv_set_);
    if (dims.size() != 3 || dims[0] != tr_.frames() || dims[1] != n || dims[2] != 3)
      throw DataError("fluctuation_velocity is not a [T][N][3] element of this trajectory",
                      name() + ":" + kFluctuationVelocity);
    if (const std::string u = h5::read_unit(dv_set_); !u.empty()) velocity_unit_ = u;
  } else {
    if (!tr_.has("velocity"))
      throw DataError("the trajectory has no velocities; dump vx vy vz in LAMMPS and import again",
                      name() + ":/particles/all/velocity");
    velocity_unit_ = tr_.unit("velocity");
    const ShearHistory& sh = tr_.shear();
    if (sh.strain.empty() && !std::isfinite(sh.nominal_rate))
      warn("no shear history (/particles/all/lees_edwards): dv = v - <v> per frame");
  }
  if (velocity_unit_.empty()) velocity_unit_ = UnitSystem{}.velocity();
  frame_.position.resize(3 * n);
  dv_.resize(3 * n);
  opened_ = true;
}

std::string AnalysisInput::length_unit() const { return units_of(doc_.file()).length; }
std::string AnalysisInput::time_unit() const { return units_of(doc_.file()).time; }

std::vector<double> AnalysisInput::masses() const {
  std::vector<double> mass = tr_.properties().mass;
  if (mass.size() != tr_.particles()) mass.assign(tr_.particles(), 1.0);
  for (double m : mass)
    if (!(m > 0) || !std::isfinite(m))
      throw DataError("a particle mass is not positive (" + std::to_string(m) + ")",
                      name() + ":/particles/all/mass");
  return mass;
}

void AnalysisInput::load_positions(size_t k) {
  frame_.position.resize(3 * tr_.particles());
  tr_.read_frame("position", k, frame_.position.data());
  parallel::count("position_frames_read", tr_.particles());
}

void AnalysisInput::load_fluctuation(size_t k) {
  if (!opened_) throw std::logic_error("AnalysisInput: open_fluctuation() first");
  const size_t n = tr_.particles();
  if (n == 0) return;
  parallel::count("grain_frames_read", n);  // the work a rank's share costs (GRANTRAJ_RANK_STATS)
  if (stored_) {
    h5::read_slab(dv_set_.get(), {k, 0, 0}, {1, n, 3}, dv_.data());
    return;
  }
  // dv from this frame's velocities with its own rate, as `unshear` stores it.
  const ShearHistory& sh = tr_.shear();
  load_positions(k);
  frame_.velocity.resize(3 * n);
  tr_.read_frame("velocity", k, frame_.velocity.data());
  dv_ = fluctuation_velocity(frame_, shear_rate(k), sh.flow_axis, sh.gradient_axis).velocity;
}

void AnalysisInput::load_grains(size_t k) {
  if (stored_) load_positions(k);
  load_fluctuation(k);
  const std::vector<double>& x = frame_.position;
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(dv_[i]))
      throw DataError(std::string("a ") + (std::isfinite(x[i]) ? "velocity" : "position") +
                          " is not finite (particle row " + std::to_string(i / 3) + ")",
                      name() + ", frame " + std::to_string(k));
}

}  // namespace grantraj::io
