#include "grantraj/io/layout.hpp"

#include "grantraj/hdf5/h5.hpp"

namespace grantraj::io {

std::string result_group(hid_t file, const std::string& name) {
  const std::string now = "/analysis/" + name, before = "/observables/" + name;
  return !h5::exists(file, now) && h5::exists(file, before) ? before : now;
}

std::string generator_observable(hid_t file, const std::string& name) {
  for (const std::string& p : {"/observables/" + name + "/value", "/observables/generator/" + name})
    if (h5::exists(file, p)) return p;
  return {};
}

}  // namespace grantraj::io
