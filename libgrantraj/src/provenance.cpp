#include "grantraj/provenance.hpp"

#include <string>

namespace grantraj {

namespace {
constexpr const char* kGroup = "/parameters/provenance";

bool needs_quotes(const std::string& s) {
  if (s.empty()) return true;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string_view("-_./=:,+@%").find(c) != std::string_view::npos))
      return true;
  return false;
}

size_t count_records(hid_t file) {
  if (!h5::exists(file, kGroup)) return 0;
  size_t n = 0;
  while (h5::exists(file, std::string(kGroup) + "/" + std::to_string(n))) ++n;
  return n;
}
}  // namespace

std::string quote_command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (i) out += ' ';
    if (!needs_quotes(a)) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

void append_provenance(hid_t file, const ProvenanceRecord& rec) {
  h5::require_group(file, kGroup);
  const std::string name = std::string(kGroup) + "/" + std::to_string(count_records(file));
  h5::Handle g = h5::create_group(file, name);
  h5::write_attr(g, "tool", rec.tool);
  h5::write_attr(g, "version", rec.version);
  h5::write_attr(g, "git_revision", rec.git_revision);
  h5::write_attr(g, "command_line", rec.command_line);
  h5::write_attr(g, "input", rec.input);
  if (!rec.references.empty()) h5::write_attr(g, "references", rec.references);
  // Only when there are any: an output made without a warning keeps its bytes.
  if (!rec.warnings.empty()) h5::write_attr(g, "warnings", rec.warnings);
  if (rec.ranks > 1) {
    h5::write_attr(g, "ranks", static_cast<int64_t>(rec.ranks));
    h5::write_attr(g, "parallel", rec.parallel);
  }
}

std::vector<ProvenanceRecord> read_provenance(hid_t file) {
  std::vector<ProvenanceRecord> out;
  const size_t n = count_records(file);
  for (size_t i = 0; i < n; ++i) {
    h5::Handle g = h5::open_group(file, std::string(kGroup) + "/" + std::to_string(i));
    auto get = [&](const char* k) { return h5::has_attr(g, k) ? h5::read_attr_string(g, k) : std::string(); };
    out.push_back({get("tool"), get("version"), get("git_revision"), get("command_line"), get("input"), {}, {}, 1, {}});
    if (h5::has_attr(g, "warnings")) out.back().warnings = h5::read_attr_strings(g, "warnings");
    out.back().parallel = get("parallel");
    if (h5::has_attr(g, "ranks")) out.back().ranks = static_cast<int>(h5::read_attr_int64(g, "ranks"));
  }
  return out;
}

}  // namespace grantraj
