// --for P% (header only): the relative accuracies whose run length an analysis tool
// predicts for each result (grantraj/io/run_length.hpp).
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace grantraj::cli {

inline void add_accuracy_option(CLI::App& app, std::vector<std::string>& values, const std::string& group) {
  app.add_option("--for", values,
                 "relative accuracy whose run length to predict per result, e.g. 2% (repeatable; default 1% 2% "
                 "5% 10%): " + group + "/run_length, printed by `show`")
      ->type_name("P%")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

}  // namespace grantraj::cli
