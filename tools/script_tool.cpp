// Tools written in Python (matplotlib draws the figures): `grantraj plot` and `grantraj
// report` exec Debian's python3 on their script, which keeps the tools' conventions
// (options, `grantraj TOOL: what: where`, exit 1 for bad data, 2 for a bad command line).
// The scripts lie beside the binary in the build tree (tools/plot-tools/) and in
// GRANTRAJ_PLOT_TOOLS_DIR (relative to the binary's directory) once installed.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tool.hpp"

#ifndef GRANTRAJ_PLOT_TOOLS_DIR
#define GRANTRAJ_PLOT_TOOLS_DIR "../share/grantraj/plot-tools"
#endif

namespace grantraj::cli {
namespace {

std::string own_directory() {
  std::vector<char> buf(4096);
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return ".";
  const std::string exe(buf.data(), static_cast<size_t>(n));
  return exe.substr(0, exe.rfind('/'));
}

class ScriptTool final : public Tool {
 public:
  ScriptTool(std::string name, std::string script, std::string summary)
      : name_(std::move(name)), script_(std::move(script)), summary_(std::move(summary)) {}
  std::string name() const override { return name_; }
  std::string summary() const override { return summary_; }
  std::string description() const override { return "a Python tool: grantraj help " + name_; }
  bool writes_document() const override { return false; }
  void configure(CLI::App&) override {}
  void run() override {}

  int main(int argc, const char* const* argv) override {
    const std::string dir = own_directory();
    std::string script;
    for (const std::string& d : {dir + "/plot-tools", dir + "/" + GRANTRAJ_PLOT_TOOLS_DIR})
      if (access((d + "/" + script_).c_str(), R_OK) == 0) {
        script = d + "/" + script_;
        break;
      }
    if (script.empty()) {
      std::fprintf(stderr, "grantraj %s: %s not found: %s/plot-tools, %s/%s\n", name_.c_str(), script_.c_str(),
                   dir.c_str(), dir.c_str(), GRANTRAJ_PLOT_TOOLS_DIR);
      return 1;
    }
    const char* env = std::getenv("GRANTRAJ_PYTHON");
    const std::string python = env && *env ? env : "/usr/bin/python3";
    // The report runs `grantraj show`: this very binary.
    setenv("GRANTRAJ", (dir + "/grantraj").c_str(), 1);
    std::vector<const char*> args{python.c_str(), script.c_str()};
    for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    std::fflush(stdout);
    execv(python.c_str(), const_cast<char* const*>(args.data()));
    std::fprintf(stderr, "grantraj %s: cannot run %s (%s): %s\n", name_.c_str(), python.c_str(), std::strerror(errno),
                 script.c_str());
    return 1;
  }

 private:
  std::string name_, script_, summary_;
};

}  // namespace

std::unique_ptr<Tool> make_plot() {
  return std::make_unique<ScriptTool>("plot", "plot.py", "every result of a document drawn, as PNG and SVG (Python)");
}
std::unique_ptr<Tool> make_report() {
  return std::make_unique<ScriptTool>("report", "report.py",
                                      "one self-contained HTML page: tables, figures, provenance (Python)");
}

}  // namespace grantraj::cli
