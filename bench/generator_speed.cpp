// The generator's stepping speed on a prepared scene, and the LAMMPS deck of the same
// state (bench/generator_speed.sh runs both side by side; see README.md section 6).
#include <omp.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "grantraj/error.hpp"
#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/lammps_deck.hpp"
#include "grantraj/generator/scene.hpp"

using namespace grantraj::gen;

int main(int argc, char** argv) {
  CLI::App app{"grantraj generator speed: atom-steps/s on a prepared scene"};
  std::string scene_file = "datasets/scenes/phi0.57_en0.7.toml", deck, cache = "/tmp/grantraj-bench/prepared.ckpt";
  int64_t prep = 50000, steps = 20000;
  std::vector<int> threads = {1};
  app.add_option("--scene", scene_file)->capture_default_str();
  app.add_option("--prep", prep, "steps sheared before timing")->capture_default_str();
  app.add_option("--steps", steps, "steps timed")->capture_default_str();
  app.add_option("--threads", threads, "thread counts to time, in turn")->capture_default_str();
  app.add_option("--cache", cache, "prepared state kept here between runs (a checkpoint)")->capture_default_str();
  std::string rule = "sheared";
  double skin = -1;
  app.add_option("--rule", rule, "rebuild rule: sheared or lammps")->check(CLI::IsMember({"sheared", "lammps"}))->capture_default_str();
  app.add_option("--skin", skin, "neighbour skin of the timed runs (default: the scene's)");
  double inner = -1;
  app.add_option("--inner-skin", inner, "inner-list skin of the sheared rule (default: the engine's)");
  app.add_option("--write-deck", deck, "write the prepared state as a LAMMPS deck running --steps into this directory");
  bool deck_frames = false;
  app.add_flag("--deck-frames", deck_frames, "the deck dumps frames and observables as lammps-deck's production does");
  CLI11_PARSE(app, argc, argv);

  const Scene sc = load_scene(scene_file);
  const std::string key = cache + "." + scene_hash(sc) + "." + std::to_string(prep);
  const bool cached = std::filesystem::exists(key);
  System s;
  if (cached) {
    s.n = grain_count(sc);  // the rest comes from the checkpoint
    s.x.resize(3 * s.n);
  } else {
    s = make_initial_state(sc);
  }
  const ContactModel m = contact_model(sc);
  {
    // Preparation from the packing (strain 1 at the default prep): slow, so cached.
    Engine e(m, sc.shear_rate, sc.skin, s);
    bool loaded = false;
    if (std::ifstream in{key, std::ios::binary}; cached && in) {
      std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      try {
        e.load_state(bytes, key);
        loaded = true;
      } catch (const grantraj::DataError&) {
        std::fprintf(stderr, "stale cache %s (another checkpoint version): run again to prepare anew\n", key.c_str());
        std::filesystem::remove(key);
        return 1;
      }
    }
    if (!loaded) {
      e.begin_segment(prep);
      for (int64_t k = 0; k < prep; ++k) e.step();
      std::filesystem::create_directories(std::filesystem::path(key).parent_path());
      const auto bytes = e.save_state();
      std::ofstream(key, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
  }
  s.step = 0;
  s.time = 0;
  if (!deck.empty()) {
    std::filesystem::create_directories(deck);
    Plan p;
    p.prod_steps = steps;
    p.segments = {{0, steps, deck_frames}};
    write_lammps_deck(sc, s, p, deck);
  }
  for (int t : threads) {
    omp_set_num_threads(t);
    System copy = s;
    Engine e(m, sc.shear_rate, skin > 0 ? skin : sc.skin, copy, rule == "lammps" ? RebuildRule::lammps : RebuildRule::sheared);
    if (inner > 0) e.set_inner_skin(inner);
    e.begin_segment(steps);
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    ContactTally tally;
    e.advance(steps - 1);
    e.step(&tally, true);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("grantraj %s isa %s skin %g threads %d: N %zu steps %lld wall %.3f s (cpu %.3f s)  %.4g atom-steps/s  rebuilds %lld refilters %lld  pairs/grain %.2f  coordination %.4f  peak RSS %.1f MB\n", rule.c_str(), isa_name(selected_isa()), skin > 0 ? skin : sc.skin, t,
                copy.n, static_cast<long long>(steps), wall, cpu, static_cast<double>(copy.n) * static_cast<double>(steps) / wall,
                static_cast<long long>(e.rebuilds()), static_cast<long long>(e.refilters()), static_cast<double>(e.pairs().size()) / static_cast<double>(copy.n), 2.0 * static_cast<double>(tally.contacts) / static_cast<double>(copy.n),
                static_cast<double>(ru.ru_maxrss) / 1024);
    // Where the time went: each thread's blocks and grains, the list updates, and the
    // rest (waits at the barriers, serial parts, the evaluations after list updates).
    const Engine::PhaseTimes ph = e.phase_times();
    std::printf("  phases, s: lists %.3f", ph.lists);
    for (size_t u = 0; u < ph.blocks.size(); ++u)
      std::printf("; thread %zu blocks %.3f grains %.3f rest %.3f", u, ph.blocks[u], ph.grains[u],
                  wall - ph.lists - ph.blocks[u] - ph.grains[u]);
    std::printf("\n");
    for (size_t u = 0; u < ph.interface.size(); ++u)
      std::printf("  thread %zu: %zu grains, %zu with a pair across the split, in %zu lines of x\n", u, ph.owned[u],
                  ph.interface[u], ph.interface_lines[u]);
  }
  return 0;
}
