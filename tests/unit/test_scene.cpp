// Scene files (docs/scenes.md): the shipped scenes parse, the canonical form round-trips
// exactly, the hash is pinned, gamma_n(en) matches docs/physics.md j.2, bad scenes name key and line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/generator/scene.hpp"

using grantraj::DataError;
using namespace grantraj::gen;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = GRANTRAJ_SOURCE_DIR;

std::vector<fs::path> dataset_scenes() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kSource / "datasets" / "scenes"))
    if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Restitution of a head-on pair of unit grains under damping gamma (docs/physics.md j.2), written
// out independently of the library.
double restitution(double gamma, double kn, double density) {
  const double m_eff = density * std::numbers::pi / 6 / 2;
  const double w0sq = kn / m_eff;
  return std::exp(-std::numbers::pi * gamma / (2 * std::sqrt(w0sq - gamma * gamma / 4)));
}

// The damping that gives en, by bisection on the forward formula (it decreases in gamma).
double gamma_by_bisection(double en, double kn, double density) {
  const double m_eff = density * std::numbers::pi / 6 / 2;
  double lo = 0, hi = 2 * std::sqrt(kn / m_eff) * (1 - 1e-15);
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    (restitution(mid, kn, density) > en ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

Scene with_mod(const std::function<void(Scene&)>& f) {
  Scene s = parse_scene("", "default");
  f(s);
  return s;
}

}  // namespace

TEST(Scene, EveryShippedSceneParses) {
  const auto files = dataset_scenes();
  ASSERT_EQ(files.size(), 16u);  // 5 phi x 3 e_n + demo
  std::set<std::string> names;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Scene s;
    ASSERT_NO_THROW(s = load_scene(f.string()));
    EXPECT_EQ(s.name, f.stem().string());
    names.insert(s.name);
    EXPECT_EQ(s.gamma_n, -1);
    EXPECT_EQ(s.d_min, 0.9);
    EXPECT_EQ(s.d_max, 1.1);
    EXPECT_EQ(s.density, 6 / std::numbers::pi);
    EXPECT_EQ(s.kt_over_kn, 2.0 / 7);
    EXPECT_EQ(s.method, ShearMethod::deform);
    if (s.name == "demo") continue;
    EXPECT_EQ(s.L, 20);
    EXPECT_EQ(s.dt, 0.02);
    EXPECT_EQ(s.shear_rate, 1e-3);
    EXPECT_EQ(s.prod_strain, 200);
    EXPECT_EQ(s.snapshot_every, 500);
    EXPECT_EQ(s.checkpoint_every, 100000);
    EXPECT_TRUE(s.record_velocity && s.record_contacts && s.record_stress);
    EXPECT_FALSE(s.record_angular_velocity || s.record_force || s.record_nonaffine);
  }
  for (const char* phi : {"0.49", "0.52", "0.55", "0.57", "0.586"})
    for (const char* en : {"0.5", "0.7", "0.9"})
      EXPECT_TRUE(names.count(std::string("phi") + phi + "_en" + en)) << phi << " " << en;
  const Scene s = load_scene((kSource / "datasets/scenes/phi0.586_en0.5.toml").string());
  EXPECT_EQ(s.phi, 0.586);
  EXPECT_EQ(s.en, 0.5);
  EXPECT_NO_THROW(load_scene((kSource / "tests/data/scene_small.toml").string()));
}

TEST(Scene, EmptyFileIsTheDefaults) {
  EXPECT_TRUE(parse_scene("", "empty.toml") == Scene{});
  EXPECT_TRUE(parse_scene("# nothing\n[box]\n[run]\n", "empty.toml") == Scene{});
}

TEST(Scene, IntegersReadAsFloatsAndWholeFloatsAsIntegers) {
  const Scene s = parse_scene("[box]\nL = 20\n[run]\ncheckpoint_every = 1e5\nprod_strain = 3\n", "x");
  EXPECT_EQ(s.L, 20.0);
  EXPECT_EQ(s.checkpoint_every, 100000);
  EXPECT_EQ(s.prod_strain, 3.0);
}

TEST(Scene, MonodisperseAndGivenDamping) {
  const Scene s = parse_scene("[particles]\ndiameter = 1\n[contact]\ngamma_n = 0.5\nmu = 0\n", "x");
  EXPECT_TRUE(s.monodisperse());
  EXPECT_EQ(s.d_min, 1.0);
  EXPECT_FALSE(s.frictional());
  EXPECT_EQ(s.damping(), 0.5);
  EXPECT_NEAR(s.en, restitution(0.5, 1, 6 / std::numbers::pi), 1e-15);  // en is the implied restitution
}

TEST(Scene, RoundTripIsExact) {
  std::vector<Scene> scenes;
  for (const auto& f : dataset_scenes()) scenes.push_back(load_scene(f.string()));
  scenes.push_back(Scene{});
  scenes.push_back(with_mod([](Scene& s) {
    s.name = "quotes \" and \\ and \t tab, ünïcode";
    s.L = 0.1 + 0.2 + 12;  // not a short decimal
    s.phi = 1.0 / 3;
    s.d_min = s.d_max = 1.0 / 7 * 7;
    s.density = std::numbers::e;
    s.kn = 12345.678901234567;
    s.kt_over_kn = 0;
    s.gamma_n = 0.123456789012345678;
    s.en = restitution(s.gamma_n, s.kn, s.density);
    s.mu = 0;
    s.dt = 1e-5;
    s.shear_rate = 3e-7;
    s.method = ShearMethod::lees_edwards;
    s.prep_strain = 0;
    s.prod_strain = std::nextafter(2.5, 3.0);
    s.snapshot_every = 1;
    s.checkpoint_every = 9007199254740993;  // above 2^53: printed as an integer, exact
    s.skin = 0.3;
    s.seed = 9223372036854775807ULL;
    s.record_velocity = false;
    s.record_angular_velocity = s.record_force = s.record_nonaffine = true;
    s.record_contacts = s.record_stress = false;
  }));
  for (const Scene& s : scenes) {
    SCOPED_TRACE(s.name);
    const std::string text = to_toml(s);
    Scene back;
    ASSERT_NO_THROW(back = parse_scene(text, "canonical")) << text;
    EXPECT_TRUE(back == s) << text;
    EXPECT_EQ(to_toml(back), text);
    EXPECT_EQ(scene_hash(back), scene_hash(s));
  }
}

TEST(Scene, CanonicalFormIsReadable) {
  const std::string t = to_toml(load_scene((kSource / "datasets/scenes/phi0.57_en0.7.toml").string()));
  for (const char* want :
       {"name = \"phi0.57_en0.7\"\n", "\nL = 20.0 ", "\nphi = 0.57 ", "\ndt = 0.02 ", "\nshear_rate = 0.001 ",
        "\ndensity = 1.909859317102744 ", "\ndiameter = { min = 0.9, max = 1.1 } ", "\nmethod = \"deform\"\n",
        "\nsnapshot_every = 500 ", "\nen = 0.7 "})
    EXPECT_NE(t.find(want), std::string::npos) << want << "\n" << t;
}

TEST(Scene, HashIsPinnedAndSeesEveryField) {
  const Scene base{};
  const std::string h = scene_hash(base);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_EQ(h.find_first_not_of("0123456789abcdef"), std::string::npos);
  // Pinned: /parameters/scene stores this hash, so the canonical form must not drift.
  EXPECT_EQ(h, "bd944d182b82c2f8");
  EXPECT_EQ(scene_hash(Scene{}), h);
  const std::vector<std::function<void(Scene&)>> mods = {
      [](Scene& s) { s.name = "other"; },
      [](Scene& s) { s.L = 11; },
      [](Scene& s) { s.phi = 0.5700000000000001; },  // one ulp
      [](Scene& s) { s.d_min = 0.95; },
      [](Scene& s) { s.d_max = 1.05; },
      [](Scene& s) { s.density = 1; },
      [](Scene& s) { s.kn = 2; },
      [](Scene& s) { s.kt_over_kn = 0.3; },
      [](Scene& s) { s.en = 0.9; },
      [](Scene& s) { s.gamma_n = 0.2; },
      [](Scene& s) { s.mu = 0.4; },
      [](Scene& s) { s.dt = 0.01; },
      [](Scene& s) { s.shear_rate = 2e-3; },
      [](Scene& s) { s.method = ShearMethod::lees_edwards; },
      [](Scene& s) { s.prep_strain = 4; },
      [](Scene& s) { s.prod_strain = 21; },
      [](Scene& s) { s.snapshot_every = 501; },
      [](Scene& s) { s.checkpoint_every = 1; },
      [](Scene& s) { s.skin = 0.25; },
      [](Scene& s) { s.seed = 2; },
      [](Scene& s) { s.record_velocity = false; },
      [](Scene& s) { s.record_angular_velocity = true; },
      [](Scene& s) { s.record_force = true; },
      [](Scene& s) { s.record_contacts = false; },
      [](Scene& s) { s.record_stress = false; },
      [](Scene& s) { s.record_nonaffine = true; },
  };
  std::set<std::string> seen{h};
  for (size_t i = 0; i < mods.size(); ++i) {
    Scene s = base;
    mods[i](s);
    EXPECT_TRUE(seen.insert(scene_hash(s)).second) << "modification " << i << " left the hash unchanged";
  }
}

// docs/physics.md j.2: unit spheres, kn = 1, m = 1 (m_eff = 1/2): gamma_n = 0.0948 gives 0.9 and
// about 0.609 gives 0.5 (values quoted to 3 digits).
TEST(Scene, DampingMatchesPhysicsNotes) {
  Scene s;
  s.en = 0.9;
  EXPECT_NEAR(s.damping(), 0.0948, 5e-5);
  s.en = 0.5;
  EXPECT_NEAR(s.damping(), 0.609, 5e-4);
  s.en = 1;
  EXPECT_EQ(s.damping(), 0);
  s.gamma_n = 0.25;
  EXPECT_EQ(s.damping(), 0.25);
}

// Inverting gamma_n(en): the forward formula gives en back to round-off (~1e-16), and a
// bisection on it finds the same gamma_n; also off the reduced units (kn, density != 1).
TEST(Scene, DampingInvertsToRestitution) {
  for (double kn : {1.0, 1e4})
    for (double density : {6 / std::numbers::pi, 2.5})
      for (double en : {0.5, 0.7, 0.9, 1.0}) {
        Scene s;
        s.kn = kn;
        s.density = density;
        s.en = en;
        const double g = s.damping();
        EXPECT_NEAR(restitution(g, kn, density), en, 1e-12) << kn << " " << density << " " << en;
        EXPECT_NEAR(g, gamma_by_bisection(en, kn, density), 1e-12 * std::sqrt(kn)) << kn << " " << en;
      }
}

struct Bad {
  std::string text;
  std::vector<std::string> what;  //!< substrings of the message (the key first)
  std::string where;              //!< "bad.toml:LINE:COL" or "bad.toml" when the key was not given
};

TEST(Scene, BadScenesNameTheKeyAndTheLine) {
  const std::vector<Bad> cases = {
      {"foo = 1\n", {"unknown key \"foo\""}, "bad.toml:1:1"},
      {"[boxx]\nL = 1\n", {"unknown key \"boxx\""}, "bad.toml:1:2"},
      {"[contact]\nkn = 1\n  kn2 = 2\n", {"unknown key \"contact.kn2\"", "kt_over_kn"}, "bad.toml:3:3"},
      {"[particles]\ndiameter = { min = 0.9, mean = 1.0 }\n",
       {"unknown key \"particles.diameter.mean\""},
       "bad.toml:2:25"},
      {"[record]\nvelocity = true\npositions = true\n", {"unknown key \"record.positions\""}, "bad.toml:3:1"},
      {"[particles]\nphi = 0.65\n", {"particles.phi", "random close packing"}, "bad.toml:2:1"},
      {"[particles]\nphi = 0.62\n", {"particles.phi", "0.61", "overlap removal"}, "bad.toml:2:1"},
      {"[particles]\nphi = -0.1\n", {"particles.phi", "> 0"}, "bad.toml:2:1"},
      {"[particles]\ndiameter = { min = 1.1, max = 0.9 }\n",
       {"particles.diameter", "above max"},
       "bad.toml:2:14"},
      {"[particles]\ndiameter = { min = 0.9 }\n", {"particles.diameter", "min and max"}, "bad.toml:2:1"},
      {"[particles]\ndiameter = 0\n", {"particles.diameter", "> 0"}, "bad.toml:2:1"},
      {"[particles]\ndensity = 0\n", {"particles.density"}, "bad.toml:2:1"},
      {"[box]\nL = 5\n", {"box.L", "4 (d_max + skin) = 5.2"}, "bad.toml:2:1"},
      {"[contact]\nkn = 0\n", {"contact.kn"}, "bad.toml:2:1"},
      {"[contact]\nkt_over_kn = -1\n", {"contact.kt_over_kn"}, "bad.toml:2:1"},
      {"[contact]\nen = 0\n", {"contact.en", "(0, 1]"}, "bad.toml:2:1"},
      {"[contact]\nen = 1.5\n", {"contact.en", "(0, 1]"}, "bad.toml:2:1"},
      {"[contact]\ngamma_n = -0.1\n", {"contact.gamma_n", ">= 0"}, "bad.toml:2:1"},
      {"[contact]\ngamma_n = 5\n", {"contact.gamma_n", "overdamps"}, "bad.toml:2:1"},
      {"[contact]\nen = 0.7\ngamma_n = 0.3\n", {"contact.en and contact.gamma_n"}, "bad.toml:3:1"},
      {"[contact]\nmu = -0.5\n", {"contact.mu"}, "bad.toml:2:1"},
      {"[run]\ndt = -0.01\n", {"run.dt", "> 0"}, "bad.toml:2:1"},
      {"[run]\ndt = 0.2\n", {"run.dt", "t_c/10 = 0.190", "d_min = 0.9"}, "bad.toml:2:1"},
      {"[contact]\nkn = 100\n",
       {"run.dt", "t_c/10 = 0.0190"},
       "bad.toml"},  // the default dt, stiffer springs
      {"[run]\nshear_rate = 0\n", {"run.shear_rate", "> 0"}, "bad.toml:2:1"},
      {"[run]\nshear_rate = 0.2\n", {"run.shear_rate", "skin"}, "bad.toml:2:1"},
      {"[run]\nmethod = \"shear\"\n", {"run.method", "lees-edwards"}, "bad.toml:2:1"},
      {"[run]\nprep_strain = -1\n", {"run.prep_strain"}, "bad.toml:2:1"},
      {"[run]\nprod_strain = 0\n", {"run.prod_strain"}, "bad.toml:2:1"},
      {"[run]\nshear_rate = 1e-20\n", {"1e15"}, "bad.toml"},
      {"[run]\nsnapshot_every = 0\n", {"run.snapshot_every"}, "bad.toml:2:1"},
      {"[run]\ncheckpoint_every = -1\n", {"run.checkpoint_every"}, "bad.toml:2:1"},
      {"[run]\nskin = 0\n", {"run.skin"}, "bad.toml:2:1"},
      {"[run]\nseed = -1\n", {"run.seed", ">= 0"}, "bad.toml:2:1"},
      {"name = \"\"\n", {"name must not be empty"}, "bad.toml:1:1"},
      // wrong types
      {"name = 3\n", {"name must be a string", "an integer"}, "bad.toml:1:1"},
      {"box = 3\n", {"box must be a table"}, "bad.toml:1:1"},
      {"[[run]]\ndt = 0.02\n", {"run must be a table", "an array"}, "bad.toml:1:3"},
      {"[box]\nL = [20]\n", {"box.L must be a number", "an array"}, "bad.toml:2:1"},
      {"[run]\ndt = \"0.02\"\n", {"run.dt must be a number", "a string"}, "bad.toml:2:1"},
      {"[run]\ndt = nan\n", {"run.dt must be finite"}, "bad.toml:2:1"},
      {"[run]\nsnapshot_every = 2.5\n", {"run.snapshot_every must be an integer"}, "bad.toml:2:1"},
      {"[run]\nmethod = 1\n", {"run.method must be a string"}, "bad.toml:2:1"},
      {"[record]\nvelocity = 1\n", {"record.velocity must be true or false"}, "bad.toml:2:1"},
      {"[particles]\ndiameter = \"1\"\n", {"particles.diameter must be a number or a table"}, "bad.toml:2:1"},
      // syntax
      {"[run\ndt = 0.02\n", {"TOML syntax error"}, "bad.toml:1:"},
      {"[run]\ndt = 0.02\ndt = 0.03\n", {"TOML syntax error"}, "bad.toml:3:"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.text);
    try {
      parse_scene(c.text, "bad.toml");
      ADD_FAILURE() << "no error";
    } catch (const DataError& e) {
      const std::string what = e.what();
      for (const std::string& w : c.what)
        EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' in: " << what;
      if (c.where.back() == ':')
        EXPECT_EQ(e.where().rfind(c.where, 0), 0u) << e.where();
      else
        EXPECT_EQ(e.where(), c.where) << what;
    }
  }
}

// At the limits: phi = 0.61, en = 1, dt just below t_c/10, L = 4 (d_max + skin), a box step of 0.9 skin/10.
TEST(Scene, LimitsAreInclusive) {
  EXPECT_NO_THROW(parse_scene("[particles]\nphi = 0.61\n", "ok"));
  EXPECT_NO_THROW(parse_scene("[contact]\nen = 1\nmu = 0\n", "ok"));
  EXPECT_NO_THROW(parse_scene("[run]\ndt = 0.19\n", "ok"));
  EXPECT_NO_THROW(parse_scene("[box]\nL = 5.2\n", "ok"));
  EXPECT_NO_THROW(parse_scene("[run]\nshear_rate = 0.09\n", "ok"));  // a box step of 0.018 = 0.9 skin/10
}

TEST(Scene, LoadNamesTheFile) {
  const fs::path dir = fs::temp_directory_path() / ("grantraj_test_scene_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / "x.toml";
  { std::ofstream(p) << "name = \"x\"\n\n[run]\n  dt = -1\n"; }
  try {
    load_scene(p.string());
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.where(), p.string() + ":4:3");
    EXPECT_NE(std::string(e.what()).find("run.dt"), std::string::npos);
  }
  try {
    load_scene((dir / "missing.toml").string());
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.where(), (dir / "missing.toml").string());
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(Scene, OverridesReplaceKeysBeforeValidation) {
  const std::string file = "[box]\nL = 20\n[run]\nprod_strain = 200\nmethod = \"deform\"\n";
  const Scene s = parse_scene(file, "f.toml",
                              {{"run.prod_strain", "20", "o1"},
                               {"run.method", "lees-edwards", "o2"},  // a bare word is a string
                               {"record.nonaffine", "true", "o3"},    // a table the file lacks
                               {"run.prod_strain", "25", "o4"}});     // the last one wins
  EXPECT_EQ(s.L, 20.0);
  EXPECT_EQ(s.prod_strain, 25.0);
  EXPECT_EQ(s.method, ShearMethod::lees_edwards);
  EXPECT_TRUE(s.record_nonaffine);
  // The scene that ran is the scene with the override: the same as writing it in the file.
  EXPECT_TRUE(parse_scene(file, "f.toml", {{"box.L", "10", "o"}}) ==
              parse_scene("[box]\nL = 10\n[run]\nprod_strain = 200\n", "g.toml"));
  struct BadOverride {
    SceneOverride o;
    std::string what;
  };
  for (const BadOverride& b : std::vector<BadOverride>{{{"run.dt", "-1", "--set run.dt=-1"}, "run.dt"},
                                                       {{"run.foo", "1", "--set run.foo=1"}, "unknown key \"run.foo\""},
                                                       {{"box", "3", "--set box=3"}, "box must be a table"},
                                                       {{"box.L.x", "3", "--set box.L.x=3"}, "box.L is not a table"},
                                                       {{"run..dt", "1", "--set run..dt=1"}, "not a key path"}}) {
    try {
      parse_scene(file, "f.toml", {b.o});
      ADD_FAILURE() << b.o.where << ": no error";
    } catch (const DataError& e) {
      EXPECT_EQ(e.where(), b.o.where);
      EXPECT_NE(std::string(e.what()).find(b.what), std::string::npos) << e.what();
    }
  }
}
