#include "grantraj/io/carry.hpp"

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <cstdio>

#include "grantraj/error.hpp"
#include "grantraj/io/links.hpp"

namespace grantraj::io {

namespace {
std::vector<std::string> member_names(hid_t loc, const std::string& path) {
  h5::Handle g = h5::open_group(loc, path);
  H5G_info_t info;
  if (H5Gget_info(g, &info) < 0) throw DataError("cannot list the group", h5::path_of(loc) + path);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[1024];
    if (H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT) < 0) continue;
    names.emplace_back(buf);
  }
  return names;
}

bool listed(const std::vector<std::string>& skip, const std::string& name) {
  return std::find(skip.begin(), skip.end(), name) != skip.end();
}

void copy_attributes(hid_t from, hid_t to) {
  H5O_info_t oi;
  if (H5Oget_info2(from, &oi, H5O_INFO_NUM_ATTRS) < 0) return;
  for (hsize_t i = 0; i < oi.num_attrs; ++i) {
    h5::Handle a(H5Aopen_by_idx(from, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT));
    char name[256];
    if (!a.valid() || H5Aget_name(a, sizeof name, name) < 0) continue;
    h5::Handle ftype(H5Aget_type(a)), space(H5Aget_space(a));
    const bool text = H5Tget_class(ftype) == H5T_STRING;
    h5::Handle mtype(text ? H5Tcopy(ftype) : H5Tget_native_type(ftype, H5T_DIR_ASCEND));
    const hssize_t points = std::max<hssize_t>(1, H5Sget_simple_extent_npoints(space));
    std::vector<char> buf(static_cast<size_t>(points) * H5Tget_size(mtype));
    if (H5Aread(a, mtype, buf.data()) < 0) throw DataError("cannot read attribute " + std::string(name), h5::path_of(from));
    if (H5Aexists(to, name) > 0) H5Adelete(to, name);
    h5::Handle b(H5Acreate2(to, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT));
    const bool ok = b.valid() && H5Awrite(b, mtype, buf.data()) >= 0;
    if (H5Tdetect_class(mtype, H5T_VLEN) > 0 || H5Tis_variable_str(mtype) > 0)
      H5Dvlen_reclaim(mtype, space, H5P_DEFAULT, buf.data());
    if (!ok) throw DataError("cannot write attribute " + std::string(name), h5::path_of(to));
  }
}

// Groups that tools add members to: real groups in a derived document; everything else
// in them is carried as one link each.
bool is_container(const std::string& path) {
  const auto slash = path.rfind('/');
  return path == "/" || path == "/particles" || path == "/parameters" || path == "/parameters/provenance" ||
         path == "/observables" || path == "/analysis" || (slash != 0 && path.substr(0, slash) == "/particles");
}

struct LinkPlan {
  std::string source;   //!< how the output names the input file
  std::string in_dir;   //!< the input's directory (its relative links resolve there)
  std::string out_dir;  //!< the output's ("" = piped: absolute links)
};

void link_member(hid_t from, hid_t to, const std::string& path, const LinkPlan& plan) {
  std::string file = plan.source, object = path;
  if (const auto l = read_external_link(from, path, plan.in_dir)) {
    // Already a reference: point at its file directly, not through the input.
    file = link_target_name(l->resolved, plan.out_dir);
    object = l->object;
  }
  if (H5Lcreate_external(file.c_str(), object.c_str(), to, path.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw DataError("cannot link " + file + ":" + object, h5::path_of(to) + path);
}

void link_group(hid_t from, hid_t to, const std::string& path, const LinkPlan& plan,
                const std::vector<std::string>& skip) {
  h5::Handle src = h5::open_group(from, path);
  h5::Handle dst = path == "/" ? h5::open_group(to, "/") : h5::require_group(to, path);
  copy_attributes(src, dst);
  for (const auto& name : member_names(from, path)) {
    const std::string child = (path == "/" ? "/" : path + "/") + name;
    if (listed(skip, child.substr(1))) continue;
    H5O_info_t oi;
    const bool group = H5Oget_info_by_name2(from, child.c_str(), &oi, H5O_INFO_BASIC, h5::link_access()) >= 0 &&
                       oi.type == H5O_TYPE_GROUP;
    if (group && is_container(child)) link_group(from, to, child, plan, skip);
    else link_member(from, to, child, plan);
  }
}

//! HDF5 1.10's H5Ocopy crashes when a write fails inside it (a full disk, a file-size
//! limit), so a copy that cannot fit is refused before it starts. What fills the disk
//! during the copy is not caught.
void check_room_for_copy(const InputDocument& in, const OutputDocument& out) {
  double need = 0;
  for (const auto& p : dataset_paths(in.file())) {
    h5::Handle d = h5::open_dataset(in.file(), p);
    need += static_cast<double>(H5Dget_storage_size(d));
  }
  need = need * 1.01 + (1 << 20);  // metadata
  const std::string dir = out.to_stdout() ? spool_directory() : out.directory();
  struct statvfs fs {};
  struct rlimit lim {};
  auto refuse = [&](const char* reason) {
    char gb[64];
    std::snprintf(gb, sizeof gb, " (a self-contained copy needs %.3g GB)", need / 1e9);
    return DataError(std::string("cannot write the document") + gb + ": " + reason, out.name());
  };
  if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && need > static_cast<double>(lim.rlim_cur))
    throw refuse("File too large");
  if (::statvfs(dir.c_str(), &fs) == 0 && need > static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize))
    throw refuse("No space left on device");
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

//! Whether writing `path` would replace a file that `in`'s links lead to.
bool replaces_a_source(const InputDocument& in, const std::string& path) {
  if (path == "-") return false;
  if (same_file(path, in.path())) return true;
  for (const auto& f : referenced_files(in.file(), in.directory()))
    if (same_file(path, f)) return true;
  return false;
}
}  // namespace

Carry parse_carry(const std::string& name) {
  if (name == "reference") return Carry::reference;
  if (name == "copy") return Carry::copy;
  throw UsageError("the carry mode is 'reference' or 'copy', not '" + name + "'");
}

OutputDocument derive_document(const InputDocument& in, const std::string& path, Carry mode,
                               const std::vector<std::string>& skip) {
  if (mode == Carry::reference && in.spooled()) {
    auto out = OutputDocument::append_to(in, path);
    for (const auto& name : skip)
      if (h5::exists(out.file(), "/" + name) && H5Ldelete(out.file(), ("/" + name).c_str(), H5P_DEFAULT) < 0)
        throw DataError("cannot replace /" + name, out.name());
    return out;
  }
  if (mode == Carry::reference && replaces_a_source(in, path)) {
    warn("the output replaces a file that the input refers to: carrying by copy");
    mode = Carry::copy;
  }
  auto out = OutputDocument::create(path);
  if (mode == Carry::copy) {
    check_room_for_copy(in, out);
    copy_contents(in.file(), out.file(), skip, true);
    return out;
  }
  const LinkPlan plan{link_target_name(in.path(), out.directory()), in.directory(), out.directory()};
  link_group(in.file(), out.file(), "/", plan, skip);
  return out;
}

void copy_contents(hid_t from, hid_t to, const std::vector<std::string>& skip, bool follow_links) {
  h5::Handle ocpypl(H5Pcreate(H5P_OBJECT_COPY));
  if (follow_links) H5Pset_copy_object(ocpypl, H5O_COPY_EXPAND_EXT_LINK_FLAG);
  auto copy = [&](hid_t src, const std::string& name, hid_t dst, const std::string& where) {
    if (H5Ocopy(src, name.c_str(), dst, name.c_str(), ocpypl, H5P_DEFAULT) < 0)
      throw DataError("cannot copy " + where + " into the output", h5::path_of(to));
  };
  for (const auto& name : member_names(from, "/")) {
    if (listed(skip, name)) continue;
    if (name != "parameters" && name != "observables" && name != "analysis") {
      copy(from, name, to, "/" + name);
      continue;
    }
    // Merged member by member, so the tool can add its own beside the copied ones.
    h5::Handle src = h5::open_group(from, "/" + name);
    h5::Handle dst = h5::require_group(to, "/" + name);
    for (const auto& member : member_names(from, "/" + name))
      if (!listed(skip, name + "/" + member)) copy(src, member, dst, "/" + name + "/" + member);
  }
}

}  // namespace grantraj::io
