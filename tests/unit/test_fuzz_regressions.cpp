// Inputs on which the libFuzzer target once crashed (tests/fuzz/regressions/): each
// must now be rejected with a DataError/UsageError, or imported, never crash. Under
// the ASan/UBSan build (.ci/run) this also checks for memory and overflow errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "synthetic_dump.hpp"

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryReproducerIsHandled) {
  grantraj::set_quiet(true);
  const fs::path dir = fs::path(GRANTRAJ_SOURCE_DIR) / "tests/fuzz/regressions";
  size_t files = 0, rejected = 0;
  std::vector<std::string> accepted;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::ifstream f(entry.path(), std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(f), {}};
    grantraj::ImportOptions opt;
    opt.dt = 0.02;
    ++files;
    try {
      synth::import_text(bytes, opt);
      accepted.push_back(entry.path().filename().string());
      continue;
    } catch (const grantraj::DataError&) {
      ++rejected;
    } catch (const grantraj::UsageError&) {
      ++rejected;
    }
  }
  EXPECT_GE(files, 12u);
  // Extreme but valid timesteps (+-9e18): imported. Every other reproducer is malformed.
  EXPECT_EQ(accepted, std::vector<std::string>{"step_diff_overflow.dump"});
  EXPECT_EQ(rejected + accepted.size(), files);
}
