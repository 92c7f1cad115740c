// grantraj q6: Steinhardt bond order per frame (the crystallisation check).
#include <cmath>

#include "frame_options.hpp"
#include "grantraj/error.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "grantraj/progress.hpp"
#include "grantraj/steinhardt.hpp"
#include "grantraj/parallel/comm.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

class Q6 final : public Tool {
 public:
  std::string name() const override { return "q6"; }
  const char* ranks_note() const override {
    return "frames shared out in contiguous shares; per-frame values assembled in frame order: bitwise equal to one process";
  }
  std::string summary() const override {
    return "Steinhardt bond order q6 per particle and global Q6 per frame (crystallisation check)";
  }
  std::string description() const override {
    return R"(
Steinhardt bond-orientational order (Steinhardt, Nelson & Ronchetti 1983) of every
selected frame. For particle i with bonds r_ij to its N_b nearest neighbours
(--neighbours, default 12) or to all neighbours with |r_ij| < --cutoff, over the
periodic images of the triclinic cell (the frame's own tilts, any |xz|):
  q_lm(i) = (1/N_b) sum_j Y_lm(r_ij/|r_ij|)                  m = -l..l
  q_l(i)  = sqrt( 4 pi/(2l+1) sum_m |q_lm(i)|^2 )            local, per particle
  Q_l     = sqrt( 4 pi/(2l+1) sum_m |<q_lm>|^2 ),  <q_lm> = (1/N) sum_i q_lm(i)
Y_lm are orthonormal spherical harmonics (--l, default 6). All results are
dimensionless (unit "1"); --cutoff is a length in the trajectory's unit (d).
Neighbours come from a cell list binned by the cell's perpendicular widths, so the
cost is linear in N.

Reference values, perfect crystals:
  fcc 0.5745 (12 nn)   hcp 0.4848 (12 nn, ideal c/a)   sc 0.3536 (6 nn)
  bcc 0.5107 with --neighbours 14 (it is 0.6285 with 8)   icosahedron 0.6633
Disorder: the LOCAL q6 does not vanish. 12 random bonds give q6 ~ 0.28 (<q6^2> = 1/N_b),
and a liquid or sheared dense packing 0.29-0.4, so q6_mean is NOT a crystallinity
sign. The GLOBAL Q6 is: bond orientations of a disordered state cancel and Q6 falls
to a small multiple of 1/sqrt(N N_b) (Q6_random_scale, per frame). The level of no
order is Q6_random = sqrt(E[Q6^2]) for uniform, independent bond directions over the
frame's own neighbour lists: a bond listed both ways (mutual) enters twice, so it is
sqrt(1 + f) Q6_random_scale for a fraction f of mutual bonds (1.3x with 12 nn in an
ideal gas, sqrt 2 with --cutoff). An ideal gas gives <Q6^2>/Q6_random^2 = 0.93-0.97
(what the lists' own correlations leave; one frame scatters as chi^2 with 13 degrees
of freedom: Q6/Q6_random from 0.7 to 1.3 in 90 % of frames); the shipped dense sheared LAMMPS box
(362 grains, phi 0.55) gives Q6 = 0.025-0.06. A crystal keeps Q6 near the
values above; a crystallite of one orientation holding a fraction X of the grains
adds about 0.57 X. Frames of 4096 particles or more run on --threads.

Output: the input document plus /analysis/q6/ (q<l>/ for --l other than 6):
  Q6 [T]           global Q_l                           1
  q6_mean [T]      mean of q_l(i) over particles        1
  q6_std [T]       its standard deviation over particles 1
  Q6_random_scale [T]  1/sqrt(N <N_b>)                   1
  Q6_random [T]    sqrt(E[Q6^2]) of random bond directions on these lists  1
  n_bonds_mean [T] mean N_b; n_isolated [T] particles with no neighbour (--cutoff;
                   left out of the means and of Q6)
  frame [T], step [T], time [T], strain [T] (if the trajectory has a shear history)
  per_particle/value [T][N]  q_l(i), rows by particle id, with --per-particle
Attributes of the group: l, neighbours, cutoff (0 = not used), frames, every,
n_particles.

Example:
  grantraj import-lammps dump.gz | grantraj q6 | grantraj export - q6
  grantraj q6 run.h5 --neighbours 14 --every 10 --per-particle -o q6.h5)";
  }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "trajectory document (- = stdin)")->capture_default_str();
    auto* nn = app.add_option("--neighbours", opt_.neighbours, "N_b nearest neighbours per particle")
                   ->check(CLI::Range(size_t{1}, size_t{1000}))
                   ->capture_default_str();
    auto* rc =
        app.add_option("--cutoff", opt_.cutoff, "use every neighbour closer than this instead (length, d)")
            ->check(CLI::PositiveNumber);
    nn->excludes(rc);
    rc->excludes(nn);
    app.add_option("--l", opt_.l, "degree l of the spherical harmonics")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    frames_.add_frames(app);
    frames_.add_every(app, "use every K-th frame of the selection")->capture_default_str();
    app.add_flag("--per-particle", per_particle_, "also store q_l of every particle, [T][N]");
  }
  void run() override {
    io::AnalysisInput in(input_);
    in.require_periodic("q6 takes neighbours as minimum images across every face");
    const io::SelectedFrames frames = frames_.select(in);
    const std::vector<size_t>& use = frames.index;
    const io::TrajectoryReader& tr = in.reader();
    const size_t n = tr.particles();
    const bool by_cutoff = opt_.cutoff > 0;
    if (n == 0) throw DataError("the trajectory has no particles: nothing to compute q6 of", in.name());
    if (!by_cutoff && n < opt_.neighbours + 1)
      throw DataError("q6 with " + std::to_string(opt_.neighbours) + " nearest neighbours needs at least " +
                          std::to_string(opt_.neighbours + 1) + " particles, the trajectory has " +
                          std::to_string(n) + " (lower --neighbours or use --cutoff)",
                      in.name());
    opt_.ids = tr.properties().id.size() == n ? tr.properties().id.data() : nullptr;

    const std::string l = std::to_string(opt_.l);
    const std::string group = "/analysis/q" + l;
    const hsize_t t = use.size();
    auto out = derive_output(in.document(), {"analysis/q" + l});
    h5::Handle g = h5::create_group(out.file(), group);
    h5::Handle per;
    if (per_particle_) {
      // Written frame by frame, so memory stays one frame whatever T x N is.
      h5::Handle pg = h5::create_group(g, "per_particle");
      const hsize_t dims[2] = {t, n};
      h5::Handle space(H5Screate_simple(2, dims, nullptr));
      h5::Handle dcpl = h5::dataset_creation({1, std::min<hsize_t>(n, hsize_t{1} << 17)});
      per = h5::Handle(H5Dcreate2(pg, "value", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT));
      if (!per.valid()) throw DataError("cannot create the per-particle dataset", out.name() + ":" + group);
      h5::write_attr(per, "unit", "1");
    }

    std::vector<double> Q(t), qmean(t), qstd(t), scale(t), random(t), bonds(t), time(t), strain(t);
    std::vector<int64_t> frame(t), step(t), isolated(t);
    const auto& sh = tr.shear();
    const bool has_strain = in.has_strain_history();
    Progress progress("q6");
    // Under mpirun each rank computes a contiguous share of the frames (the per-frame
    // values are then assembled in frame order); the frame axes come from metadata.
    const parallel::Comm& comm = parallel::world();
    if (comm.size() > 1 && per_particle_) throw UsageError("--per-particle: write the per-particle values with one process");
    const parallel::Share mine = comm.share(use.size());
    for (size_t i = 0; i < use.size(); ++i) {
      const size_t k = use[i];
      frame[i] = static_cast<int64_t>(k);
      step[i] = tr.step()[k];
      time[i] = tr.time()[k];
      strain[i] = has_strain ? sh.strain[k] : std::nan("");
    }
    for (size_t i = mine.begin; i < mine.end; ++i) {
      const size_t k = use[i];
      in.load_positions(k);
      SteinhardtResult r;
      try {
        r = steinhardt(tr.boxes()[k], in.position(), n, opt_);
      } catch (const DataError& e) {
        throw DataError(e.what(), in.name() + ": frame " + std::to_string(k) + " (step " +
                                      std::to_string(tr.step()[k]) + ")");
      }
      Q[i] = r.Q;
      qmean[i] = r.q_mean;
      qstd[i] = r.q_std;
      bonds[i] = r.bonds_mean;
      scale[i] = 1 / std::sqrt(static_cast<double>(r.counted) * r.bonds_mean);
      random[i] = r.Q_random;
      isolated[i] = static_cast<int64_t>(r.isolated);
      if (per_particle_) h5::write_slab(per.get(), {i, 0}, {1, n}, r.q.data());
      progress.update(static_cast<double>(i + 1 - mine.begin) / static_cast<double>(mine.size()), "frame " + std::to_string(k));
    }
    progress.finish();
    for (auto* v : {&Q, &qmean, &qstd, &scale, &random, &bonds}) comm.assemble(*v);
    std::vector<double> iso(isolated.begin(), isolated.end());  // counts below 2^53: exact as doubles
    comm.assemble(iso);
    for (size_t i = 0; i < t; ++i) isolated[i] = static_cast<int64_t>(iso[i]);

    const std::string time_unit = in.time_unit();
    h5::write_attr(g, "l", static_cast<int64_t>(opt_.l));
    h5::write_attr(g, "neighbours", static_cast<int64_t>(by_cutoff ? 0 : opt_.neighbours));
    h5::write_attr(g, "cutoff", by_cutoff ? opt_.cutoff : 0.0);
    h5::write_attr(g, "cutoff_unit", in.length_unit());
    h5::write_attr(g, "frames", frames.range());
    h5::write_attr(g, "every", static_cast<int64_t>(frames_.sel.every));
    h5::write_attr(g, "n_particles", static_cast<int64_t>(n));
    h5::write_attr(g, "definition",
                   "q_lm(i) = (1/N_b) sum_j Y_lm(r_ij/|r_ij|); q_l = sqrt(4pi/(2l+1) sum_m |q_lm|^2); "
                   "Q_l from the particle average of q_lm");
    h5::write_dataset(g, "Q" + l, Q, {t}, "1");
    h5::write_dataset(g, "q" + l + "_mean", qmean, {t}, "1");
    h5::write_dataset(g, "q" + l + "_std", qstd, {t}, "1");
    h5::write_dataset(g, "Q" + l + "_random_scale", scale, {t}, "1");
    h5::write_dataset(g, "Q" + l + "_random", random, {t}, "1");
    h5::write_dataset(g, "n_bonds_mean", bonds, {t}, "1");
    h5::write_dataset(g, "n_isolated", isolated, {t}, "1");
    h5::write_dataset(g, "frame", frame, {t}, "1");
    h5::write_dataset(g, "step", step, {t}, "1");
    h5::write_dataset(g, "time", time, {t}, time_unit);
    if (has_strain) h5::write_dataset(g, "strain", strain, {t}, "1");
    if (per_particle_) {
      // step and time beside value, as H5MD elements have them (export --particle uses them).
      h5::hard_link(out.file(), group + "/step", group + "/per_particle/step");
      h5::hard_link(out.file(), group + "/time", group + "/per_particle/time");
    }
    per.reset();
    finish_output(out, in.document().identity());
  }

 private:
  std::string input_ = "-";
  SteinhardtOptions opt_;
  FrameOptions frames_;
  bool per_particle_ = false;
};

}  // namespace

std::unique_ptr<Tool> make_q6() { return std::make_unique<Q6>(); }

}  // namespace grantraj::cli
