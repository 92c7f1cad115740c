// SCENE and --set KEY=VALUE (header only): the scene a generator tool runs, with keys of the
// file replaced from the command line (a make variable, a parameter sweep).
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/generator/scene.hpp"

namespace grantraj::cli {

struct SceneOptions {
  std::string path;
  std::vector<std::string> sets;

  void add(CLI::App& app) {
    app.add_option("SCENE", path, "scene file (TOML, docs/scenes.md; - = stdin)")->required();
    app.add_option("--set", sets,
                   "KEY=VALUE: replace a key of the scene file (e.g. run.prod_strain=20; repeatable)")
        ->type_name("KEY=VALUE")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  std::string where() const { return path == "-" ? "stdin" : path; }
  //! SCENE and its --set options as a command line takes them (for "continue with: ...").
  std::string arguments() const {
    std::string a = path;
    for (const std::string& s : sets) a += " --set " + s;
    return a;
  }
  gen::Scene load() const {
    std::vector<gen::SceneOverride> overrides;
    for (const std::string& s : sets) {
      const size_t eq = s.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
        throw UsageError("--set " + s + ": expected KEY=VALUE, e.g. --set run.prod_strain=20");
      overrides.push_back({s.substr(0, eq), s.substr(eq + 1), "--set " + s});
    }
    return gen::load_scene(path, overrides);
  }
};

}  // namespace grantraj::cli
