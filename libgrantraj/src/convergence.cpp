#include "grantraj/convergence.hpp"

#include <algorithm>
#include <cmath>

#include "grantraj/error.hpp"
#include "grantraj/run_length.hpp"

namespace grantraj::convergence {

Target parse_target(const std::string& text) {
  const size_t eq = text.find('=');
  const auto bad = [&] {
    return UsageError("--target " + text + ": expected NAME=P% (relative) or NAME=VALUE (absolute), e.g. D_yy=2%");
  };
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) throw bad();
  Target t;
  t.name = text.substr(0, eq);
  t.text = text;
  std::string v = text.substr(eq + 1);
  t.relative = v.back() == '%';
  if (t.relative) v.pop_back();
  size_t used = 0;
  try {
    t.accuracy = std::stod(v, &used);
  } catch (const std::exception&) {
    throw bad();
  }
  if (used != v.size() || !(t.accuracy > 0) || !std::isfinite(t.accuracy)) throw bad();
  if (t.relative) t.accuracy /= 100;
  try {
    table_of(t.name);  // a known result
  } catch (const UsageError& e) {
    throw UsageError("--target " + text + ": " + e.what());
  }
  return t;
}

std::string table_of(const std::string& name) {
  if (name.size() == 4 && name.rfind("D_", 0) == 0 && std::string("xyz").find(name[2]) != std::string::npos &&
      std::string("xyz").find(name[3]) != std::string::npos)
    return "diffusion";
  if (name == "T" || name == "var_x" || name == "var_y" || name == "var_z" || name == "G2_x" || name == "G2_y" ||
      name == "G2_z")
    return "velocity";
  if (name.rfind("E(k", 0) == 0 && name.back() == ')') return "spectrum";
  if (name == "xi") return "kinetic_theory";
  throw UsageError(name +
                   " is not a result; one of D_ij (D_xx, D_yy, D_xz, ...), T, var_x/y/z, G2_x/y/z, xi, E(kN) (shell N)");
}

Check check(const Target& t, double length, double x, double s) {
  Check c;
  c.value = x;
  c.error = s;
  c.achieved = t.relative ? s / std::fabs(x) : s;
  c.holds = std::isfinite(c.achieved) && c.achieved <= t.accuracy;
  c.needed = t.relative ? run_length::needed(length, x, s, t.accuracy) : run_length::needed_absolute(length, s, t.accuracy);
  return c;
}

double next_length(const Rule& r, double length, const std::vector<double>& needed, double budget) {
  double want = length * r.min_growth;
  for (double n : needed)
    want = std::max(want, std::isfinite(n) ? r.margin * n : length * r.max_growth);
  want = std::min(want, length * r.max_growth);
  return std::min(want, budget);
}

}  // namespace grantraj::convergence
