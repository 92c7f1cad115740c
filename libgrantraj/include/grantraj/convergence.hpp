// Running to a stated accuracy (`grantraj converge`, docs/tradeoffs.md "Running to an
// accuracy"): targets such as D_yy=2% or T=1e-3, each checked against a result's block
// error, and the stopping rule: every target held at two successive checks, the next
// length the largest predicted need times a margin, growing by 1.25 to 4 times a check.
#pragma once
#include <string>
#include <vector>

namespace grantraj::convergence {

struct Target {
  std::string name;      //!< a result of a run_length table: D_yy, T, var_x, G2_y, E(k2), ...
  double accuracy = 0;   //!< relative (a fraction) or absolute (the result's unit)
  bool relative = true;  //!< written with a %
  std::string text;      //!< as given, for messages
};

//! NAME=P% (relative) or NAME=VALUE (absolute, > 0); UsageError otherwise.
Target parse_target(const std::string& text);

//! Which tool's table holds the result: "diffusion" (D_ij), "velocity" (T, var_i, G2_i)
//! "kinetic_theory" (xi) or "spectrum" (E(kN)); UsageError for another name.
std::string table_of(const std::string& name);

struct Check {
  double value = 0, error = 0;  //!< the result and its block error
  double achieved = 0;          //!< error / |value| (relative targets) or error
  bool holds = false;           //!< achieved <= accuracy
  double needed = 0;            //!< the run length that reaches the accuracy (same unit as length)
};

//! The target checked on a result x +- s from a run of `length`.
Check check(const Target& t, double length, double x, double s);

struct Rule {
  double margin = 1.2;       //!< the next length: the largest predicted need times this
  double min_growth = 1.25;  //!< at least this factor per extension (the second check too)
  double max_growth = 4;     //!< at most this factor (a noisy first error bar)
  int successive = 2;        //!< checks in a row at which every target must hold
};

//! The length to extend to after a check at `length` (capped at `budget`), given each
//! target's predicted need; `length` itself where the budget is reached.
double next_length(const Rule& r, double length, const std::vector<double>& needed, double budget);

}  // namespace grantraj::convergence
