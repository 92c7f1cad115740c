// Sizes as people type them ("512M", "2G", "1.5GiB"): for memory budgets.
#pragma once
#include <cstddef>
#include <string>

namespace grantraj {

//! N[B|K|KiB|M|MiB|G|GiB] (binary multiples) as bytes; std::invalid_argument for anything
//! else, a size that is not positive, or one beyond size_t (the caller names its option).
size_t parse_byte_size(const std::string& text);

}  // namespace grantraj
