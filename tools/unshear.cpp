// grantraj unshear: non-affine displacements and fluctuation velocities of a sheared trajectory.
#include <algorithm>
#include <cmath>

#include "grantraj/error.hpp"
#include "grantraj/input_checks.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "grantraj/mean_profile.hpp"
#include "grantraj/progress.hpp"
#include "grantraj/shear_flow.hpp"
#include "grantraj/unshear.hpp"
#include "region_option.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

class UnshearTool final : public Tool {
 public:
  std::string name() const override { return "unshear"; }
  std::string summary() const override { return "remove the mean shear flow: non-affine displacements, fluctuation velocities"; }
  std::string description() const override {
    return R"(
Adds to the trajectory
  /particles/all/nonaffine_displacement  u(t) = x_u(t) - x_u(0) - x * integral rate (z_u - z0) dt'
                                         minus the centre-of-mass drift   [length]
  /particles/all/fluctuation_velocity    dv = v - rate (z - z0') x, z0' chosen per frame so
                                         that <dv_x> = 0, the frame's mean dv_y and dv_z
                                         removed too (needs velocities)   [velocity]
  /analysis/unshear/                  z0, the per-frame velocity-profile slope against the
                                         imposed rate, the removed drift
x_u are the unwrapped positions (image flags, each frame's own tilts); the integral
runs over frame intervals with rate*dt = the change of the box strain, so box flips and
a varying rate are handled; z0 = zlo of the first frame (LAMMPS's stream reference).
--mean-flow measured: dv is taken about each frame's measured mean field instead (the
paper's "instantaneous mean field"): after the imposed profile, each of --slabs equal
slabs along z (default: about 2 mean diameters thick) has its own mean dv removed,
component by component. Slabs of 2 d hold enough grains that their means do not eat
the fluctuations (a slab of n grains removes about 1/n of the variance).
--mean-flow profile: for a flow the box does not impose (walls moved, no tilt; or any
box): the measured mean velocity profile U(z), averaged over the whole run in bins of
--bin-width along the gradient z (default half the mean diameter), linearly interpolated, is removed
from the displacements along each grain's path, u = x_u - x_u(0) - integral U(z(t')) dt'
(trapezoid; in a tilted box plus each image's velocity), then the centre-of-mass drift,
and from the velocities, dv = v - U(z). Time-averaged, not per frame: a frame's own
slab means would remove that frame's collective fluctuations, which are part of the
motion measured, and hold few grains. Adds profile_position, profile_velocity,
profile_count and measured_shear_rate (the slope over --region LO,HI along the gradient,
default the filled bins more than 3 d from either end) to /analysis/unshear. The axes,
any of the LAMMPS conventions (flow x or y, gradient y or z), are --flow-axis and
--gradient-axis, or detected (said on stderr): the gradient is the one direction with
walls (box@boundary none) where there is exactly one, else the shear history's (z); the
flow is the component of U with the largest spread across the gradient bins. They are
stored as /analysis/unshear@flow_axis and @gradient_axis, and vpdf, msd-tensor and
ktcompare take --region along that gradient. On a sheared
periodic box it agrees with the default (the imposed profile) within the profile's noise.
--mean-flow measured removes the slab means from dv only: with no tilt, u keeps the
mean flow (an advective D), and unshear warns.
Quadrature: trapezoid (default; biases D_xx by rate^2 Delta^2 D_zz / 12 for a snapshot
interval Delta) or hermite (adds Delta^2 (vz_a - vz_b)/12; exact for cubic z(t), helps
only while Delta is shorter than the velocity decorrelation time).

Example:
  grantraj import-lammps dump.gz | grantraj unshear | grantraj msd-tensor -o msd.h5)";
  }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "trajectory document (- = stdin)")->capture_default_str();
    app.add_option("--quadrature", quadrature_, "trapezoid or hermite")
        ->check(CLI::IsMember({"trapezoid", "hermite"}))
        ->capture_default_str();
    app.add_flag("!--keep-drift", remove_drift_, "do not remove the centre-of-mass drift");
    app.add_option("--mean-flow", mean_flow_, "imposed profile, each frame's measured slabs (dv only), or the run's measured profile (u and dv)")
        ->check(CLI::IsMember({"imposed", "measured", "profile"}))
        ->capture_default_str();
    app.add_option("--slabs", slabs_, "with --mean-flow measured: slabs along z (default: about 2 d thick)")
        ->check(CLI::Range(1, 100000));
    app.add_option("--bin-width", bin_width_, "with --mean-flow profile: bin width along z [length] (default d/2)")
        ->check(CLI::PositiveNumber);
    region_.add(app, "with --mean-flow profile: the bulk for measured_shear_rate");
    const auto axis = CLI::IsMember({"x", "y", "z"});
    app.add_option("--flow-axis", flow_axis_, "with --mean-flow profile: the flow direction (default: detected)")
        ->check(axis);
    app.add_option("--gradient-axis", gradient_axis_,
                   "with --mean-flow profile: the gradient direction (default: the walls' normal, else the shear's)")
        ->check(axis);
  }
  void run() override {
    io::AnalysisInput in(input_);
    const io::TrajectoryReader& tr = in.reader();
    const Quadrature q = quadrature_ == "hermite" ? Quadrature::hermite : Quadrature::trapezoid;
    const bool have_v = tr.has("velocity");
    const bool measured = mean_flow_ == "measured";
    if (mean_flow_ != "imposed" && !have_v)
      throw DataError("--mean-flow " + mean_flow_ + " needs velocities, and the trajectory has none", in.name());
    if ((bin_width_ > 0 || region_.get() || !flow_axis_.empty() || !gradient_axis_.empty()) && mean_flow_ != "profile")
      throw UsageError("--bin-width, --region, --flow-axis and --gradient-axis need --mean-flow profile");
    if (!flow_axis_.empty() && flow_axis_ == gradient_axis_)
      throw UsageError("--flow-axis and --gradient-axis are both " + flow_axis_ + ": give two different axes");
    if (slabs_ > 0 && !measured) throw UsageError("--slabs needs --mean-flow measured");
    if (q == Quadrature::hermite && !have_v)
      throw DataError("--quadrature hermite needs velocities, and the trajectory has none", in.name());
    const ShearHistory& sh = tr.shear();
    if (!in.has_strain_history())
      throw DataError("the trajectory has no shear history (/particles/all/lees_edwards)", in.name());
    // The strain against the cells, the check the Python module runs on arrays.
    if (std::any_of(sh.strain.begin(), sh.strain.end(), [](double s) { return s != 0; })) try {
        check_strain_history(tr.boxes(), sh.strain, sh.flow_axis, sh.gradient_axis);
      } catch (const DataError& e) {
        throw DataError(e.what(), in.name() + ": " + e.where());
      }
    if (mean_flow_ == "profile") {
      if (q == Quadrature::hermite) throw UsageError("--quadrature hermite needs the imposed profile");
      return run_profile(in);
    }
    auto out = derive_output(in.document());
    for (const char* old : {"/particles/all/nonaffine_displacement", "/particles/all/fluctuation_velocity",
                            "/analysis/unshear"})
      if (h5::exists(out.file(), old)) H5Ldelete(out.file(), old, H5P_DEFAULT);

    const size_t n = tr.particles(), t = tr.frames();
    const std::string len_unit = tr.unit("position");
    const std::string vel_unit = have_v ? tr.unit("velocity") : "";
    io::ElementWriter u_out(out.file(), "nonaffine_displacement", H5T_NATIVE_DOUBLE, n, len_unit, {});
    std::optional<io::ElementWriter> dv_out;
    if (have_v) dv_out.emplace(out.file(), "fluctuation_velocity", H5T_NATIVE_DOUBLE, n, vel_unit, io::Chunking{});
    const double z0 = t > 0 ? tr.boxes()[0].origin[sh.gradient_axis] : 0.0;
    Unshear un(tr.properties(), sh.flow_axis, sh.gradient_axis, z0, q, remove_drift_);
    size_t slabs = slabs_;
    if (measured && slabs == 0 && t > 0) {
      const double lz = tr.boxes()[0].edges(sh.gradient_axis, sh.gradient_axis);
      slabs = std::max<size_t>(1, static_cast<size_t>(std::lround(lz / (2 * io::mean_diameter(tr.properties().diameter)))));
    }
    std::vector<double> u, z0s, slopes, rates, flow_rms;
    Progress progress("unshear");
    for (size_t k = 0; k < t; ++k) {
      const Frame f = tr.frame(k);
      un.add(f, sh.strain[k], u);
      u_out.append(u.data());
      if (have_v) {
        const double rate = in.shear_rate(k);
        FluctuationFrame fl = fluctuation_velocity(f, rate, sh.flow_axis, sh.gradient_axis);
        if (measured) remove_slab_means(f, slabs, fl.velocity, sh.gradient_axis);
        dv_out->append(fl.velocity.data());
        z0s.push_back(fl.z0);
        slopes.push_back(fl.profile_slope);
        flow_rms.push_back(fl.flow_rms);
        rates.push_back(rate);
      }
      progress.update(static_cast<double>(k + 1) / static_cast<double>(t), "frame " + std::to_string(k + 1));
    }
    progress.finish();
    u_out.link_time(out.file());
    if (dv_out) dv_out->link_time(out.file());

    h5::Handle g = h5::create_group(out.file(), "/analysis/unshear");
    h5::write_attr(g, "quadrature", quadrature_);
    if (measured) {
      h5::write_attr(g, "mean_flow", mean_flow_);
      h5::write_attr(g, "slabs", static_cast<int64_t>(slabs));
    }
    h5::write_scalar<double>(g, "z0_integral", z0, len_unit);
    h5::write_dataset(g, "drift", un.drift(), {t, 3}, len_unit);
    if (have_v) {
      h5::write_dataset(g, "z0", z0s, {t}, len_unit);
      h5::write_dataset(g, "velocity_profile_slope", slopes, {t}, in.units().rate());
      const double mean_ratio =
          check_profile_slope(slopes, rates, flow_rms, tr.boxes()[0].edges(sh.gradient_axis, sh.gradient_axis));
      h5::write_scalar<double>(g, "slope_over_shear_rate", mean_ratio, "1");
      bool tilted = false;
      for (double r : rates) tilted = tilted || r != 0;
      if (measured && !tilted)
        warn("--mean-flow measured removes each frame's slab means from dv only, and the box has no tilt: "
             "u keeps the mean flow (an advective D); use --mean-flow profile");
    }
    finish_output(out, in.document().identity());
  }

 private:
  void run_profile(io::AnalysisInput& in) const;
  int gradient_of(const io::AnalysisInput& in) const;
  int flow_of(const MeanProfile& profile) const;

  std::string input_ = "-";
  std::string quadrature_ = "trapezoid", mean_flow_ = "imposed";
  size_t slabs_ = 0;
  double bin_width_ = 0;
  std::string flow_axis_, gradient_axis_;
  RegionOption region_;
  bool remove_drift_ = true;
};

//! --gradient-axis, else the one direction with walls, else the shear history's; said on stderr.
int UnshearTool::gradient_of(const io::AnalysisInput& in) const {
  const int shear = in.reader().shear().gradient_axis, wall = wall_normal(in.reader().periodic());
  const int g = !gradient_axis_.empty() ? gradient_axis_[0] - 'x' : wall >= 0 ? wall : shear;
  if (!quiet() && gradient_axis_.empty())
    std::fprintf(stderr, "unshear: gradient along %c: %s\n", "xyz"[g],
                 wall >= 0 ? "the one direction with walls (box@boundary none)"
                           : "the shear history's (no single walled direction)");
  return g;
}

//! --flow-axis, else the profile component that varies most across the gradient; said on stderr.
int UnshearTool::flow_of(const MeanProfile& profile) const {
  if (!flow_axis_.empty()) return flow_axis_[0] - 'x';
  const int f = profile.flow_axis();
  const std::array<double, 3> s = profile.spread();
  if (!quiet())
    std::fprintf(stderr, "unshear: flow along %c: the mean velocity component that varies most across %c "
                         "(spread of the bin means x %.4g, y %.4g, z %.4g)\n",
                 "xyz"[f], "xyz"[profile.gradient_axis()], s[0], s[1], s[2]);
  return f;
}

//! --mean-flow profile: one pass for the run's profile, a second for u and dv.
void UnshearTool::run_profile(io::AnalysisInput& in) const {
  const io::TrajectoryReader& tr = in.reader();
  const ShearHistory& sh = tr.shear();
  const size_t n = tr.particles(), t = tr.frames();
  if (t == 0) throw DataError("the trajectory has no frames", in.name());
  const int g = gradient_of(in);
  if (!flow_axis_.empty() && flow_axis_[0] - 'x' == g)
    throw UsageError("--flow-axis " + flow_axis_ + " is the gradient axis: give another");
  const Box& b0 = tr.boxes()[0];
  const double lo = b0.origin[g], len = b0.edges(g, g);
  const double d = io::mean_diameter(tr.properties().diameter);
  const double width = bin_width_ > 0 ? bin_width_ : d / 2;
  MeanProfile profile(lo, lo + len, std::max<size_t>(1, static_cast<size_t>(std::lround(len / width))), g);
  for (size_t k = 0; k < t; ++k) profile.add(tr.frame(k));
  const int flow = flow_of(profile);
  // The shear history's tilt moves images along its own axes only; other axes need a box
  // that does not tilt their way.
  const bool shear_axes = flow == sh.flow_axis && g == sh.gradient_axis;
  if (!shear_axes)
    for (size_t k = 0; k < t; ++k)
      if (tr.boxes()[k].edges(g, flow) != 0)
        throw DataError(std::string("the box tilts along ") + "xyz"[flow] + " across " + "xyz"[g] +
                            ", and the shear history is along other axes: a profile along these is not supported",
                        in.name() + ": frame " + std::to_string(k));
  auto out = derive_output(in.document());
  for (const char* old : {"/particles/all/nonaffine_displacement", "/particles/all/fluctuation_velocity",
                          "/analysis/unshear"})
    if (h5::exists(out.file(), old)) H5Ldelete(out.file(), old, H5P_DEFAULT);
  const std::string len_unit = tr.unit("position"), vel_unit = tr.unit("velocity");
  io::ElementWriter u_out(out.file(), "nonaffine_displacement", H5T_NATIVE_DOUBLE, n, len_unit, {});
  io::ElementWriter dv_out(out.file(), "fluctuation_velocity", H5T_NATIVE_DOUBLE, n, vel_unit, io::Chunking{});
  ProfileUnshear un(tr.properties(), profile, flow, remove_drift_);
  std::vector<double> u, dv;
  Progress progress("unshear");
  for (size_t k = 0; k < t; ++k) {
    un.add(tr.frame(k), shear_axes && sh.offset.size() == t ? sh.offset[k] : 0.0, u, &dv);
    u_out.append(u.data());
    dv_out.append(dv.data());
    progress.update(static_cast<double>(k + 1) / static_cast<double>(t), "frame " + std::to_string(k + 1));
  }
  progress.finish();
  u_out.link_time(out.file());
  dv_out.link_time(out.file());
  const std::array<double, 2> fit =
      region_.bounds.empty() ? profile.core(3 * d) : std::array{region_.bounds[0], region_.bounds[1]};
  const double slope = profile.slope(flow, fit[0], fit[1]);
  double rate = 0;  // the imposed rate acts along the shear history's axes only
  for (size_t k = 0; shear_axes && k < t; ++k) rate += in.shear_rate(k) / static_cast<double>(t);
  check_profile_slope({slope}, {rate}, {}, len);

  h5::Handle grp = h5::create_group(out.file(), "/analysis/unshear");
  h5::write_attr(grp, "quadrature", quadrature_);
  h5::write_attr(grp, "mean_flow", mean_flow_);
  h5::write_attr(grp, "flow_axis", std::string(1, "xyz"[flow]));
  h5::write_attr(grp, "gradient_axis", std::string(1, "xyz"[g]));
  h5::write_dataset(grp, "drift", un.drift(), {t, 3}, len_unit);
  h5::write_dataset(grp, "profile_position", profile.centres(), {profile.bins()}, len_unit);
  h5::write_dataset(grp, "profile_velocity", profile.mean(), {profile.bins(), 3}, vel_unit);
  h5::write_dataset(grp, "profile_count", profile.count(), {profile.bins()});
  h5::write_scalar<double>(grp, "measured_shear_rate", slope, "1/" + in.time_unit());
  h5::write_dataset(grp, "measured_shear_rate_region", std::vector<double>{fit[0], fit[1]}, {2}, len_unit);
  finish_output(out, in.document().identity());
  if (!quiet())
    std::fprintf(stderr, "unshear: measured profile slope %.6g 1/%s over %c %.6g..%.6g %s\n", slope,
                 in.time_unit().c_str(), "xyz"[g], fit[0], fit[1], len_unit.c_str());
}

}  // namespace

std::unique_ptr<Tool> make_unshear() { return std::make_unique<UnshearTool>(); }

}  // namespace grantraj::cli
