#include "grantraj/io/run_length.hpp"

#include <cmath>
#include <cstdio>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/run_length.hpp"

namespace grantraj::io {

void set_span(RunLengthTable& t, const TrajectoryReader& r, size_t first, size_t last,
              const std::string& time_unit) {
  const auto& strain = r.shear().strain;
  const bool strained = strain.size() == r.frames() && last < strain.size() && strain[last] != strain[first];
  t.length = strained ? std::fabs(strain[last] - strain[first]) : r.time().at(last) - r.time().at(first);
  t.unit = strained ? "1" : time_unit;
}

void add_result(RunLengthTable& t, const std::string& name, double value, double error,
                const std::vector<double>& blocks) {
  t.names.push_back(name);
  t.value.push_back(value);
  t.error.push_back(error);
  t.exponent.push_back(blocks.empty() ? std::nan("") : run_length::exponent(blocks));
}

void write_run_length(hid_t loc, const RunLengthTable& t) {
  const size_t nr = t.names.size(), na = t.accuracy.size();
  std::vector<double> need, rel;
  for (size_t r = 0; r < nr; ++r) {
    rel.push_back(t.value[r] != 0 ? t.error[r] / std::fabs(t.value[r]) : std::nan(""));
    for (double a : t.accuracy) need.push_back(run_length::needed(t.length, t.value[r], t.error[r], a));
    if (t.blocks >= run_length::kExponentBlocks && t.exponent[r] < run_length::kExponentWarning)
      warn(t.names[r] + "'s error does not fall with the length across the " + std::to_string(t.blocks) +
           " blocks (exponent " + std::to_string(t.exponent[r]).substr(0, 5) +
           ", 1/2 if independent): the blocks may be correlated or drift, and the predicted run length is too short");
  }
  h5::Handle g = h5::create_group(loc, "run_length");
  h5::write_attr(g, "results", t.names);
  if (!t.condition.empty()) h5::write_attr(g, "condition", t.condition);
  h5::write_attr(g, "law",
                 std::string("needed = length (error / (accuracy |value|))^2: the error of a mean over "
                             "independent blocks falls as 1/sqrt(length); exponent: the fall measured across "
                             "the run's blocks (1/2 if independent); needed is uncertain by a factor "
                             "1 +- sqrt(2/(blocks-1)) from the error bar's own noise"));
  h5::write_dataset(g, "accuracy", t.accuracy, {na}, "1");
  h5::write_dataset(g, "needed", need, {nr, na}, t.unit);
  h5::write_dataset(g, "value", t.value, {nr});
  h5::write_dataset(g, "error", t.error, {nr});
  h5::write_dataset(g, "relative_error", rel, {nr}, "1");
  h5::write_dataset(g, "exponent", t.exponent, {nr}, "1");
  h5::write_scalar<double>(g, "length", t.length, t.unit);
  h5::write_scalar<int64_t>(g, "blocks", static_cast<int64_t>(t.blocks), "1");
}

RunLengthTable read_run_length(hid_t file, const std::string& group, const std::string& where) {
  const std::string g = group + "/run_length";
  if (!h5::exists(file, g + "/needed")) throw DataError("no " + g, where);
  RunLengthTable t;
  h5::Handle grp = h5::open_group(file, g);
  t.names = h5::read_attr_strings(grp, "results");
  t.accuracy = h5::read_dataset<double>(file, g + "/accuracy");
  t.value = h5::read_dataset<double>(file, g + "/value");
  t.error = h5::read_dataset<double>(file, g + "/error");
  t.exponent = h5::read_dataset<double>(file, g + "/exponent");
  t.length = h5::read_dataset<double>(file, g + "/length").at(0);
  t.blocks = static_cast<size_t>(h5::read_dataset<int64_t>(file, g + "/blocks").at(0));
  h5::Handle nd = h5::open_dataset(file, g + "/length");
  t.unit = h5::read_unit(nd);
  if (t.value.size() != t.names.size() || t.error.size() != t.names.size())
    throw DataError(g + ": results, value and error differ in length", where);
  return t;
}

std::vector<double> parse_accuracies(const std::vector<std::string>& args) {
  if (args.empty()) return run_length::kDefaultAccuracies;
  std::vector<double> out;
  for (const std::string& a : args) {
    const bool percent = !a.empty() && a.back() == '%';
    double v = std::nan("");
    size_t used = 0;
    try {
      v = std::stod(a.substr(0, a.size() - (percent ? 1 : 0)), &used);
    } catch (const std::exception&) {
    }
    if (percent) v /= 100;
    if (used + (percent ? 1 : 0) != a.size() || !(v > 0 && v < 1))
      throw UsageError("--for " + a + ": expected a relative accuracy such as 2% or 0.02 (between 0 and 1)");
    out.push_back(v);
  }
  return out;
}

std::string describe_run_length(hid_t file, const std::string& group) {
  const std::string g = group + "/run_length";
  if (!h5::exists(file, g + "/needed")) return {};
  h5::Handle grp = h5::open_group(file, g);
  const auto names = h5::read_attr_strings(grp, "results");
  const auto acc = h5::read_dataset<double>(file, g + "/accuracy");
  const auto need = h5::read_dataset<double>(file, g + "/needed");
  const auto rel = h5::read_dataset<double>(file, g + "/relative_error");
  const auto ex = h5::read_dataset<double>(file, g + "/exponent");
  const double length = h5::read_dataset<double>(file, g + "/length").at(0);
  const int64_t blocks = h5::read_dataset<int64_t>(file, g + "/blocks").at(0);
  h5::Handle nd = h5::open_dataset(file, g + "/needed");
  const std::string unit = h5::read_unit(nd);
  const std::string what = unit == "1" ? "strain" : "time [" + unit + "]";
  char buf[256];
  std::snprintf(buf, sizeof buf, "  run length for a relative error of");
  std::string out = buf;
  for (double a : acc) {
    std::snprintf(buf, sizeof buf, " %10.3g%%", 100 * a);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "  (%s; this run %.4g, %lld blocks, +-%.0f%%; the error's fall ~ length^-a):\n",
                what.c_str(), length, static_cast<long long>(blocks),
                100 * run_length::needed_relative_uncertainty(static_cast<size_t>(blocks)));
  out += buf;
  if (h5::has_attr(grp, "condition")) out += "    (" + h5::read_attr_string(grp, "condition") + ")\n";
  for (size_t r = 0; r < names.size() && r < rel.size(); ++r) {
    std::snprintf(buf, sizeof buf, "    %-8s now %5.2g%%, needs", names[r].c_str(), 100 * rel[r]);
    out += buf;
    for (size_t a = 0; a < acc.size(); ++a) {
      std::snprintf(buf, sizeof buf, " %10.4g", need.at(r * acc.size() + a));
      out += buf;
    }
    std::snprintf(buf, sizeof buf, "   a = %.2f\n", ex[r]);
    out += buf;
  }
  return out;
}

}  // namespace grantraj::io
