// grantraj converge: runs a scene until every stated accuracy holds (or a budget ends),
// extending the run with `generate --extend` and checking it with the analysis tools
// themselves (run as child processes of this binary, so the estimators and their
// options are the tools' own), by the rule of grantraj/convergence.hpp.
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>

#include "grantraj/convergence.hpp"
#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/run_length.hpp"
#include "scene_options.hpp"
#include "tool.hpp"

extern char** environ;

namespace grantraj::cli {
namespace {
namespace fs = std::filesystem;
namespace cv = grantraj::convergence;

double children_cpu() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

//! Runs this binary with `args` (args[0] the tool); DataError naming `where` unless it exits 0.
void run_self(const std::vector<std::string>& args, const std::string& where) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::vector<char*> argv{const_cast<char*>(exe.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw DataError("cannot start grantraj " + args[0], where);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {  // an interrupted extension: its checkpoint stays for a rerun
    std::signal(WTERMSIG(status), SIG_DFL);
    std::raise(WTERMSIG(status));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw DataError("grantraj " + args[0] + " failed (exit " + std::to_string(WEXITSTATUS(status)) + ")", where);
}

//! A length rounded up to two significant digits (a run length a person reads).
double round_up(double s) {
  const double p = std::pow(10.0, std::floor(std::log10(s)) - 1);
  return std::ceil(s / p - 1e-9) * p;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

class Converge final : public Tool {
 public:
  std::string name() const override { return "converge"; }
  bool carries_input() const override { return false; }
  std::string summary() const override { return "run a scene until stated accuracies hold (D_yy=2% ...)"; }
  std::string description() const override {
    return R"(
Generates the scene (as `generate`, --set KEY=VALUE too) to the starting production
strain, analyses it with the tools that own each result (unshear + msd-tensor for D_ij,
vpdf for T, var_i, G2_i, ktcompare for xi, spectrum for E(kN)), and from each result's block error
predicts the production strain each --target needs (the error of a mean over
independent blocks falls as 1/sqrt(strain): docs/physics.md e). It then extends the
run (`generate --extend`) and checks again, until every target holds at two successive
checks, or --max-strain is reached: then it says which target was not met and what it
would cost, and exits 1. The rule (docs/tradeoffs.md): the next strain is the largest
predicted need times --margin, at least 1.25 and at most 4 times the last; the errors
come from the tools' fixed block counts (8 for D, 10 for the velocity moments and the
spectrum). --fit-strain (default 1,2, the campaign's window) and --msd-blocks are passed to msd-tensor,
--threads to generate. The window must stay fixed: one growing with the blocks (lag
strain 1 to half a block) keeps a block's relative error from falling with its length,
and the law would not hold. The first strain must give blocks
longer than the window's end (8 blocks, window 1,2: strain 16 at least).

--target NAME=P% is relative, NAME=VALUE absolute (the result's unit); NAME is D_xx,
D_yy, D_zz, D_xy, D_xz, D_yz, T, var_x|y|z, G2_x|y|z, xi (D_yy/D_KT) or E(kN), the N-th
trusted shell.
The finished OUTPUT is a plain `generate` run of the last strain (the same bytes as
`generate SCENE --set run.prod_strain=S -o OUTPUT`); OUTPUT.converge/ keeps the last
analyses' results and checks.tsv (one row per check and target). Interrupted (Ctrl-C), it
continues where it stopped when run again.

Example:
  grantraj converge datasets/scenes/demo.toml -o run.h5 --target D_yy=2% --target T=1% --max-strain 200)";
  }
  void configure(CLI::App& app) override {
    scene_.add(app);
    app.add_option("--target", targets_, "NAME=P% or NAME=VALUE, e.g. D_yy=2% (repeatable)")
        ->required()
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--max-strain", budget_, "the budget: the longest production strain to run")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--start-strain", start_, "the first production strain (default: the scene's)")
        ->check(CLI::PositiveNumber);
    app.add_option("--fit-strain", fit_strain_,
                   "msd-tensor's --fit-strain LO,HI for the D targets: fixed as the run grows")
        ->capture_default_str();
    app.add_option("--msd-blocks", msd_blocks_, "msd-tensor's --blocks for the D targets")->check(CLI::Range(2, 1000));
    app.add_option("--margin", rule_.margin, "the next strain is the largest predicted need times this")
        ->check(CLI::Range(1.0, 10.0))
        ->capture_default_str();
  }
  void run() override;

 private:
  void open_checks();
  void generate(double strain, bool extend);
  //! The first run, or where a converge run again stands; returns its strain.
  double start(double strain);
  [[noreturn]] void out_of_budget(double strain, const std::vector<double>& needed,
                                  const std::vector<bool>& holds) const;
  std::string next_file() const { return work_ + "/next"; }
  std::vector<std::string> generate_args(double strain) const;
  std::map<std::string, io::RunLengthTable> analyse() const;
  bool report(int k, double strain, const std::map<std::string, io::RunLengthTable>& tables,
              std::vector<double>& needed, std::vector<bool>& holds);

  SceneOptions scene_;
  std::vector<std::string> targets_;
  std::vector<cv::Target> parsed_;
  double budget_ = 200, start_ = 0;
  std::string fit_strain_ = "1,2";
  size_t msd_blocks_ = 0;
  cv::Rule rule_;
  std::string work_;
  FILE* tsv_ = nullptr;
  double cpu_run_ = 0;  // CPU seconds of the generate children
};

std::vector<std::string> Converge::generate_args(double strain) const {
  std::vector<std::string> a{"generate", scene_.path};
  for (const std::string& s : scene_.sets)
    if (s.rfind("run.prod_strain=", 0) != 0) a.insert(a.end(), {"--set", s});
  a.insert(a.end(), {"--set", "run.prod_strain=" + number(strain), "-o", common_.output, "-q"});
  if (common_.threads > 0) a.insert(a.end(), {"--threads", std::to_string(common_.threads)});
  return a;
}

std::map<std::string, io::RunLengthTable> Converge::analyse() const {
  std::map<std::string, io::RunLengthTable> tables;
  for (const cv::Target& t : parsed_) tables[cv::table_of(t.name)];
  const std::string& run = common_.output;
  const auto file = [&](const std::string& table) { return work_ + "/" + table + ".h5"; };
  // xi comes from ktcompare, which needs vpdf's T and msd-tensor's D in one document.
  const bool kt = tables.count("kinetic_theory") > 0;
  if (kt || tables.count("diffusion")) {
    const std::string u = work_ + "/unsheared.h5";
    run_self({"unshear", run, "-o", u, "-q"}, run);
    if (kt) run_self({"vpdf", u, "-o", work_ + "/unsheared_velocity.h5", "-q"}, run);
    std::vector<std::string> a{"msd-tensor", kt ? work_ + "/unsheared_velocity.h5" : u, "-o", file("diffusion"), "-q"};
    if (!fit_strain_.empty()) a.insert(a.end(), {"--fit-strain", fit_strain_});
    if (msd_blocks_ > 0) a.insert(a.end(), {"--blocks", std::to_string(msd_blocks_)});
    run_self(a, run);
    if (kt) run_self({"ktcompare", file("diffusion"), "-o", file("kinetic_theory"), "-q"}, run);
  }
  for (auto& [table, out] : tables) {
    if (table == "velocity" || table == "spectrum")
      run_self({table == "velocity" ? "vpdf" : "spectrum", run, "-o", file(table), "-q"}, run);
    auto in = io::InputDocument::open(file(table));
    out = io::read_run_length(in.file(), "/analysis/" + table, file(table));
  }
  return tables;
}

bool Converge::report(int k, double strain, const std::map<std::string, io::RunLengthTable>& tables,
                      std::vector<double>& needed, std::vector<bool>& holds) {
  bool all = true;
  needed.clear();
  holds.clear();
  std::fprintf(stderr, "converge: check %d at strain %s:", k, number(strain).c_str());
  for (const cv::Target& t : parsed_) {
    const io::RunLengthTable& tab = tables.at(cv::table_of(t.name));
    size_t r = 0;
    while (r < tab.names.size() && tab.names[r] != t.name) ++r;
    if (r == tab.names.size()) throw DataError("no result " + t.name + " (a shell beyond the trusted ones?)", work_);
    const cv::Check c = cv::check(t, strain, tab.value[r], tab.error[r]);
    all = all && c.holds;
    needed.push_back(c.needed);
    holds.push_back(c.holds);
    std::fprintf(stderr, " %s %.5g +- %.2g%s (%s %s, needs %s)", t.name.c_str(), c.value, t.relative ? 100 * c.achieved : c.achieved,
                 t.relative ? "%" : "", c.holds ? "holds" : "short of", t.text.c_str(), number(c.needed).c_str());
    std::fprintf(tsv_, "%d\t%.10g\t%s\t%.10g\t%.10g\t%.10g\t%d\t%.10g\t%zu\n", k, strain, t.text.c_str(), c.value,
                 c.error, c.achieved, c.holds ? 1 : 0, c.needed, tab.blocks);
  }
  std::fprintf(stderr, "\n");
  std::fflush(tsv_);
  return all;
}

void Converge::open_checks() {
  fs::create_directories(work_);
  const bool fresh = !fs::exists(work_ + "/checks.tsv");
  tsv_ = std::fopen((work_ + "/checks.tsv").c_str(), fresh ? "w" : "a");
  if (!tsv_) throw DataError("cannot write checks.tsv", work_);
  if (fresh) std::fprintf(tsv_, "check\tstrain\ttarget\tvalue\terror\tachieved\tholds\tneeded\tblocks\n");
}

void Converge::generate(double strain, bool extend) {
  std::vector<std::string> a = generate_args(strain);
  if (extend) a.push_back("--extend");
  if (fs::exists(common_.output + ".ckpt")) a.push_back("--resume");  // an interrupted run or extension
  const double before = children_cpu();
  run_self(a, common_.output);
  cpu_run_ += children_cpu() - before;
}

double Converge::start(double strain) {
  // Run again: an interrupted extension goes on to the strain it was for (OUTPUT.converge/
  // next); a finished run is checked as it is.
  const std::string& out = common_.output;
  if (fs::exists(out + ".ckpt") && fs::exists(out) && fs::exists(next_file())) {
    std::FILE* f = std::fopen(next_file().c_str(), "r");
    if (!f || std::fscanf(f, "%lf", &strain) != 1) throw DataError("unreadable", next_file());
    std::fclose(f);
    generate(strain, true);
  } else if (fs::exists(out) && !fs::exists(out + ".ckpt")) {
    auto in = io::InputDocument::open(out);
    strain = h5::read_dataset<double>(in.file(), "/parameters/scene/run/prod_strain").at(0);
  } else {
    generate(strain, false);
  }
  return strain;
}

void Converge::out_of_budget(double strain, const std::vector<double>& needed, const std::vector<bool>& holds) const {
  std::string failed;
  for (size_t i = 0; i < parsed_.size(); ++i)
    if (!holds[i])
      failed += " " + parsed_[i].text + " needs strain " + number(needed[i]) + " (about " +
                number(cpu_run_ / strain * std::max(0.0, needed[i] - strain)) + " CPU-s more at this run's rate);";
  throw DataError("not every target held within --max-strain " + number(budget_) + ":" + failed +
                      " the run of strain " + number(strain) + " is kept",
                  common_.output);
}

void Converge::run() {
  if (common_.output == "-") throw UsageError("converge needs -o FILE: the run is extended in place");
  for (const std::string& t : targets_) parsed_.push_back(cv::parse_target(t));
  const gen::Scene scene = scene_.load();  // a bad scene fails here, before any work
  work_ = common_.output + ".converge";
  open_checks();
  double strain = start(start_ > 0 ? start_ : scene.prod_strain);
  int streak = 0;
  std::vector<double> needed;
  std::vector<bool> holds;
  for (int k = 1;; ++k) {
    const double before = children_cpu();
    const auto tables = analyse();
    const double cpu_analysis = children_cpu() - before;
    streak = report(k, strain, tables, needed, holds) ? streak + 1 : 0;
    const double next = std::min(round_up(cv::next_length(rule_, strain, needed, budget_)), budget_);
    if (streak >= rule_.successive || !(next > strain * 1.0001))
      fs::remove(work_ + "/unsheared.h5");  // as large as the run; the results keep their numbers
    if (streak >= rule_.successive) {
      std::fprintf(stderr, "converge: every target held at %d successive checks: %s is a run of strain %s (CPU %.0f s "
                   "generating, the last analysis %.0f s)\n", rule_.successive, common_.output.c_str(),
                   number(strain).c_str(), cpu_run_, cpu_analysis);
      break;
    }
    if (!(next > strain * 1.0001)) out_of_budget(strain, needed, holds);
    std::fprintf(stderr, "converge: extending to strain %s\n", number(next).c_str());
    if (std::FILE* f = std::fopen(next_file().c_str(), "w")) {
      std::fprintf(f, "%.17g\n", next);
      std::fclose(f);
    }
    generate(next, true);
    strain = next;
  }
  std::fclose(tsv_);
}

}  // namespace

std::unique_ptr<Tool> make_converge() { return std::make_unique<Converge>(); }

}  // namespace grantraj::cli
