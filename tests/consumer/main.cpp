#include <cstdio>

#include "grantraj/box.hpp"
#include "grantraj/version.hpp"

int main() {
  const auto b = grantraj::Box::from_lammps(0, 2, 0, 3, 0, 4, 0, 1, 0);
  std::printf("grantraj %s volume %g\n", grantraj::kVersion, b.volume());
  return b.volume() == 24.0 ? 0 : 1;
}
