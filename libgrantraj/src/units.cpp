#include "grantraj/units.hpp"

namespace grantraj {

namespace {
struct Style {
  const char* name;
  UnitSystem units;
};
// LAMMPS's `units` documentation: distance, time, mass; force where it is not their product.
const std::vector<Style>& styles() {
  static const std::vector<Style> s = {
      {"lj", UnitSystem{}},
      {"si", {"m", "s", "kg", ""}},
      {"cgs", {"cm", "s", "g", ""}},
      {"micro", {"um", "us", "pg", ""}},
      {"nano", {"nm", "ns", "ag", ""}},
      {"real", {"Angstrom", "fs", "g/mol", "kcal/mol/Angstrom"}},
      {"metal", {"Angstrom", "ps", "g/mol", "eV/Angstrom"}},
  };
  return s;
}
}  // namespace

const std::vector<std::string>& lammps_unit_styles() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Style& s : styles()) n.push_back(s.name);
    return n;
  }();
  return names;
}

std::optional<UnitSystem> lammps_unit_system(const std::string& style) {
  for (const Style& s : styles())
    if (style == s.name) return s.units;
  return std::nullopt;
}

}  // namespace grantraj
