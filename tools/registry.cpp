#include "tool.hpp"

namespace grantraj::cli {

std::vector<std::unique_ptr<Tool>> all_tools() {
  std::vector<std::unique_ptr<Tool>> tools;
  tools.push_back(make_import_lammps());
  tools.push_back(make_unshear());
  tools.push_back(make_msd_tensor());
  tools.push_back(make_show());
  tools.push_back(make_export());
  tools.push_back(make_vpdf());
  tools.push_back(make_ktcompare());
  return tools;
}

}  // namespace grantraj::cli
