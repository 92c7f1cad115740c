#include "grantraj/io/carry.hpp"

#include <algorithm>

#include "grantraj/error.hpp"

namespace grantraj::io {

void copy_contents(hid_t from, hid_t to, const std::vector<std::string>& skip) {
  H5G_info_t info;
  if (H5Gget_info(from, &info) < 0) throw DataError("cannot list the input document", h5::path_of(from));
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[1024];
    if (H5Lget_name_by_idx(from, "/", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT) < 0) continue;
    names.emplace_back(buf);
  }
  for (const auto& name : names) {
    if (std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
    if (name == "parameters" || name == "observables") {
      // Merge level by level so the tool can add its own members beside the copied ones.
      h5::Handle src = h5::open_group(from, "/" + name);
      h5::Handle dst = h5::require_group(to, "/" + name);
      H5G_info_t sub;
      H5Gget_info(src, &sub);
      for (hsize_t j = 0; j < sub.nlinks; ++j) {
        char buf[1024];
        if (H5Lget_name_by_idx(src, ".", H5_INDEX_NAME, H5_ITER_INC, j, buf, sizeof buf, H5P_DEFAULT) < 0) continue;
        if (std::find(skip.begin(), skip.end(), name + "/" + buf) != skip.end()) continue;
        if (H5Ocopy(src, buf, dst, buf, H5P_DEFAULT, H5P_DEFAULT) < 0)
          throw DataError("cannot copy /" + name + "/" + buf + " into the output", h5::path_of(to));
      }
      continue;
    }
    if (H5Ocopy(from, name.c_str(), to, name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
      throw DataError("cannot copy /" + name + " into the output", h5::path_of(to));
  }
}

}  // namespace grantraj::io
