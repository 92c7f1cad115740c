#include "grantraj/io/links.hpp"

#include <algorithm>
#include <filesystem>
#include <set>
#include <utility>

#include "grantraj/error.hpp"

namespace grantraj::io {

namespace fs = std::filesystem;

std::optional<ExternalLink> read_external_link(hid_t loc, const std::string& path, const std::string& dir) {
  H5L_info_t info;
  if (H5Lget_info(loc, path.c_str(), &info, h5::link_access()) < 0 || info.type != H5L_TYPE_EXTERNAL) return {};
  std::vector<char> val(info.u.val_size);
  const char* file = nullptr;
  const char* object = nullptr;
  unsigned flags = 0;
  if (H5Lget_val(loc, path.c_str(), val.data(), val.size(), H5P_DEFAULT) < 0 ||
      H5Lunpack_elink_val(val.data(), val.size(), &flags, &file, &object) < 0)
    throw DataError("cannot read the link", h5::path_of(loc) + path);
  ExternalLink l{path, file, object, file};
  if (!fs::path(l.file).is_absolute() && !dir.empty()) l.resolved = (fs::path(dir) / l.file).lexically_normal().string();
  return l;
}

namespace {
struct Walk {
  std::string dir;
  std::vector<ExternalLink> links;
};

herr_t collect_link(hid_t group, const char* name, const H5L_info_t* info, void* data) {
  if (info->type != H5L_TYPE_EXTERNAL) return 0;
  auto& walk = *static_cast<Walk*>(data);
  try {  // no exception may cross HDF5's C frames: an unreadable link is skipped
    if (auto l = read_external_link(group, std::string("/") + name, walk.dir)) walk.links.push_back(std::move(*l));
  } catch (const DataError&) {
  }
  return 0;
}
}  // namespace

std::vector<ExternalLink> external_links(hid_t file, const std::string& dir) {
  Walk walk{dir, {}};
  // H5Lvisit recurses through hard links only: the links of this file, not of its sources.
  if (H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect_link, &walk) < 0)
    throw DataError("cannot list the document's links", h5::path_of(file));
  return walk.links;
}

void check_external_links(hid_t file, const std::string& dir, const std::string& where) {
  for (const auto& l : external_links(file, dir)) {
    // HDF5's own search (absolute, then beside the document) decides; we only explain.
    const hid_t obj = H5Oopen(file, l.link.c_str(), h5::link_access());
    if (obj >= 0) {
      H5Oclose(obj);
      continue;
    }
    if (!fs::exists(l.resolved))
      throw BrokenLink("the document refers to " + l.resolved + " for " + l.link + ", and that file is missing (moved or deleted?)", where);
    throw BrokenLink("the document refers to " + l.resolved + ":" + l.object + " for " + l.link +
                         ", and that file or object cannot be opened (replaced?)",
                     where);
  }
}

std::vector<std::string> referenced_files(hid_t file, const std::string& dir) {
  std::set<std::string> files;
  for (const auto& l : external_links(file, dir)) files.insert(l.resolved);
  return {files.begin(), files.end()};
}

std::string link_target_name(const std::string& target, const std::string& to_dir) {
  const fs::path abs = fs::absolute(target).lexically_normal();
  if (to_dir.empty()) return abs.string();
  const fs::path rel = abs.lexically_relative(fs::absolute(to_dir).lexically_normal());
  return rel.empty() ? abs.string() : rel.string();
}

void make_links_relative(hid_t file, const std::string& dir) {
  for (const auto& l : external_links(file, "")) {
    if (!fs::path(l.file).is_absolute()) continue;
    const std::string name = link_target_name(l.file, dir);
    if (name == l.file) continue;
    if (H5Ldelete(file, l.link.c_str(), H5P_DEFAULT) < 0 ||
        H5Lcreate_external(name.c_str(), l.object.c_str(), file, l.link.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
      throw DataError("cannot rewrite the link to " + l.file, h5::path_of(file) + l.link);
  }
}

namespace {
using Seen = std::set<std::pair<unsigned long, haddr_t>>;

void visit_group(hid_t file, const std::string& path, Seen& seen, std::vector<std::string>& out) {
  h5::Handle g(H5Gopen2(file, path.c_str(), h5::group_access()));
  if (!g.valid()) return;
  H5G_info_t info;
  if (H5Gget_info(g, &info) < 0) return;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[1024];
    if (H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT) < 0) continue;
    const std::string child = (path == "/" ? "/" : path + "/") + buf;
    H5O_info_t oi;
    if (H5Oget_info_by_name2(file, child.c_str(), &oi, H5O_INFO_BASIC, h5::link_access()) < 0) continue;  // dangling
    if (!seen.insert({oi.fileno, oi.addr}).second) continue;
    if (oi.type == H5O_TYPE_DATASET) out.push_back(child);
    if (oi.type == H5O_TYPE_GROUP) visit_group(file, child, seen, out);
  }
}
}  // namespace

std::vector<std::string> dataset_paths(hid_t file) {
  Seen seen;
  std::vector<std::string> out;
  H5O_info_t root;
  if (H5Oget_info_by_name2(file, "/", &root, H5O_INFO_BASIC, H5P_DEFAULT) >= 0) seen.insert({root.fileno, root.addr});
  visit_group(file, "/", seen, out);
  return out;
}

void share_link(hid_t file, const std::string& target, const std::string& link) {
  if (H5Lcreate_hard(file, target.c_str(), file, link.c_str(), H5P_DEFAULT, H5P_DEFAULT) >= 0) return;
  // The target is in another file (reached through an external link): hard links cannot
  // cross files, a soft link resolves through the same path.
  if (H5Lcreate_soft(target.c_str(), file, link.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw DataError("cannot link " + target, h5::path_of(file) + link);
}

}  // namespace grantraj::io
