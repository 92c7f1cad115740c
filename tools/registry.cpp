#include "tool.hpp"

namespace grantraj::cli {

std::vector<std::unique_ptr<Tool>> all_tools() {
  std::vector<std::unique_ptr<Tool>> tools;
  tools.push_back(make_generate());
  tools.push_back(make_converge());
  tools.push_back(make_import_lammps());
  tools.push_back(make_unshear());
  tools.push_back(make_msd_tensor());
  tools.push_back(make_show());
  tools.push_back(make_export());
  tools.push_back(make_export_lammps());
  tools.push_back(make_pack());
  tools.push_back(make_vpdf());
  tools.push_back(make_ktcompare());
  tools.push_back(make_spectrum());
  tools.push_back(make_integral_length());
  tools.push_back(make_q6());
  tools.push_back(make_plot());
  tools.push_back(make_report());
  tools.push_back(make_lammps_deck());
  return tools;
}

}  // namespace grantraj::cli
