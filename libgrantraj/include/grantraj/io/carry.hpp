// Tools carry forward what they read: the output starts as a copy of the input's
// top-level groups (H5Ocopy keeps hard links inside a copied group shared).
#pragma once
#include <string>
#include <vector>

#include "grantraj/hdf5/h5.hpp"

namespace grantraj::io {

//! Copies every top-level object of `from` into `to`, except the names in `skip`
//! (e.g. an observable group the tool is about to rewrite).
void copy_contents(hid_t from, hid_t to, const std::vector<std::string>& skip = {});

}  // namespace grantraj::io
