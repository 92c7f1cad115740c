// grantraj lammps-deck: the LAMMPS input for a scene (same initial state, same plan).
#include "grantraj/generator/lammps_deck.hpp"

#include <cstdio>
#include <filesystem>

#include "grantraj/error.hpp"
#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/plan.hpp"
#include "grantraj/generator/scene.hpp"
#include "initial_options.hpp"
#include "scene_options.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

namespace fs = std::filesystem;

class LammpsDeck final : public Tool {
 public:
  std::string name() const override { return "lammps-deck"; }
  std::string summary() const override { return "write the LAMMPS input (in.lammps + data file) of a scene"; }
  std::string description() const override {
    return R"(
Writes DIR/in.lammps and DIR/data.grantraj: the scene's initial state (the same
overlap-free packing and velocities as `grantraj generate`, from the same seed) and
its run plan, for LAMMPS pair gran/hooke/history + fix nve/sphere + fix deform xz
erate ... remap v flip yes (docs/scenes.md, docs/physics.md j). The production run dumps
DIR/dump.lammps (id type radius mass x y z ix iy iz v omega f, %.17g, sorted ids: what
import-lammps reads losslessly) every run.snapshot_every steps, and
DIR/observables.lammps (virial pressure tensor, mean coordination).
--initial FILE [--frame K] writes that state instead (as `generate --initial` reads it),
so that LAMMPS and the generator start from one state.

The runs are cut into segments that start one step before each box flip: LAMMPS
2021/2022 loses the remap-v velocity shift of grains a flip wraps across z unless a
run's setup wraps them first (docs/physics.md a.11); there is no mid-run write_restart for
the same reason. DIR is created; an existing non-empty DIR is refused without --force.

Example:
  grantraj lammps-deck datasets/scenes/demo.toml -o demo-lammps
  cd demo-lammps && mpirun -np 4 lmp -in in.lammps
  grantraj import-lammps demo-lammps/dump.lammps -o demo-lammps.h5)";
  }
  bool writes_document() const override { return false; }
  void configure(CLI::App& app) override {
    scene_.add(app);
    initial_.add(app);
    app.add_option("-o,--output", dir_, "directory to create for the deck")->required();
    app.add_flag("--force", force_,
                 "write into an existing, non-empty directory (replacing the deck's files)");
  }
  void run() override {
    const gen::Scene scene = scene_.load();
    const std::string where = scene_.where();
    if (scene.method != gen::ShearMethod::deform)
      throw DataError("run.method = \"lees-edwards\" has no LAMMPS equivalent: the deck needs \"deform\"",
                      where);
    const fs::path dir(dir_);
    std::error_code ec;
    if (fs::exists(dir, ec)) {
      if (!fs::is_directory(dir, ec)) throw DataError("exists and is not a directory", dir_);
      if (!fs::is_empty(dir, ec) && !force_)
        throw DataError("the directory exists and is not empty (--force writes into it)", dir_);
    } else if (!fs::create_directories(dir, ec) || ec) {
      throw DataError("cannot create the directory: " + ec.message(), dir_);
    }
    const auto initial = initial_.load(scene, [&](const std::string& w) { warn(w); });
    gen::PackingReport packing;
    const gen::System s = initial ? initial->system : gen::make_initial_state(scene, &packing);
    if (initial) packing = initial->packing;
    const gen::Plan plan = gen::make_plan(scene, s.cell.xz);
    gen::write_lammps_deck(scene, s, plan, dir_);
    if (!common_.quiet) {
      std::fprintf(stderr,
                   "grantraj lammps-deck: %s/in.lammps + data.grantraj: %zu grains (phi %.4g), %lld steps in "
                   "%zu runs, "
                   "a frame every %lld steps\n  run it with:  cd %s && mpirun -np 4 lmp -in in.lammps\n"
                   "  then:         grantraj import-lammps %s/dump.lammps -o run.h5\n",
                   dir_.c_str(), s.n, packing.phi, static_cast<long long>(plan.total()), plan.segments.size(),
                   static_cast<long long>(scene.snapshot_every), dir_.c_str(), dir_.c_str());
    }
  }

 private:
  SceneOptions scene_;
  InitialOptions initial_;
  std::string dir_;
  bool force_ = false;
};

}  // namespace

std::unique_ptr<Tool> make_lammps_deck() { return std::make_unique<LammpsDeck>(); }

}  // namespace grantraj::cli
