// External links between documents: a derived document refers to what it carries
// from its input instead of copying it (docs/file-format.md, "Carried by reference").
// HDF5 resolves a relative link against the directory of the file that holds it, so
// a link is stored relative to that directory (or absolute in a piped document).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"

namespace grantraj::io {

//! One external link found in a document.
struct ExternalLink {
  std::string link;         //!< where it is in the document, e.g. /particles/all/position
  std::string file;         //!< the target file as stored in the link
  std::string object;       //!< the target object's path in that file
  std::string resolved;     //!< the target file as a path from here (absolute or as given)
};

//! The link at `path` of `loc` when it is an external link (not followed), else nothing.
//! `dir` resolves a relative target, as below.
std::optional<ExternalLink> read_external_link(hid_t loc, const std::string& path, const std::string& dir);

//! The external links of `file`, found through its own groups (not through other
//! files). `dir` is the directory of the document (for resolving relative targets;
//! empty for a piped document).
std::vector<ExternalLink> external_links(hid_t file, const std::string& dir);

//! A document refers to a file or object that cannot be opened: a moved or deleted
//! source (the remedy is the caller's: put it back, or carry inputs by copy).
class BrokenLink : public DataError {
 public:
  using DataError::DataError;
};

//! Throws BrokenLink naming the missing file and the document (`where`) when a link's
//! target file or object cannot be opened.
void check_external_links(hid_t file, const std::string& dir, const std::string& where);

//! The distinct files `file` refers to (resolved), sorted.
std::vector<std::string> referenced_files(hid_t file, const std::string& dir);

//! How a document at `to_dir` (empty: piped, so absolute) names `target`, a path valid
//! from here: relative to `to_dir`, or absolute.
std::string link_target_name(const std::string& target, const std::string& to_dir);

//! Renames the absolute link targets of a document about to be placed in `dir` relative
//! to it (a piped document's links are absolute until it lands in a file).
void make_links_relative(hid_t file, const std::string& dir);

//! Every dataset reachable from `file` through hard, soft and external links, each once
//! (as H5Ovisit lists them, but following links into other files), in name order.
std::vector<std::string> dataset_paths(hid_t file);

//! Links `link` to `target` in the same file: a hard link where the target lives in this
//! file, a soft link where it is reached through an external link (H5MD shares step and
//! time between elements).
void share_link(hid_t file, const std::string& target, const std::string& link);

}  // namespace grantraj::io
