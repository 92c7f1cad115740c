#include "extend.hpp"

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/document.hpp"
#include "health.hpp"
#include "part_file.hpp"

namespace grantraj::gen::run {

Checkpoint read_end_state(const std::string& path, const Scene& sc, Observables& obs) {
  auto in = io::InputDocument::open(path);
  const hid_t f = in.file();
  const std::string group = std::string("/parameters/generator/") + kEndState;
  if (!h5::exists(f, group))
    throw DataError("no " + group + ": not a finished run of this version of grantraj generate, so it "
                        "cannot be extended (run the longer production from the start)",
                    path);
  // A tool's output (unshear's) links to the run's /parameters: its frames are not the run's.
  for (const char* link : {"/parameters", "/parameters/generator"}) {
    H5L_info_t info;
    if (H5Lget_info(f, link, &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_HARD)
      throw DataError(std::string(link) + " links to another file: a tool's output, not a finished run "
                                          "(extend the run it was made from)",
                      path);
  }
  const double was = h5::read_dataset<double>(f, "/parameters/scene/run/prod_strain").at(0);
  Scene same = sc;
  same.prod_strain = was;
  h5::Handle g = h5::open_group(f, group);
  const std::string hash = h5::read_attr_string(g, "scene_hash");
  if (hash != scene_hash(same))
    throw DataError("the run is of another scene (hash " + hash + ", the scene's with run.prod_strain = " +
                        fmt(was, 6) + " " + scene_hash(same) +
                        "): extend with the scene it ran, changing run.prod_strain only",
                    path);
  if (!(sc.prod_strain > was))
    throw DataError("its production strain is " + fmt(was, 6) + ", not shorter than run.prod_strain = " +
                        fmt(sc.prod_strain, 6) + ": nothing to extend (--set run.prod_strain=LONGER)",
                    path);
  const std::string written_by = h5::read_attr_string(g, "grantraj_version");
  if (written_by != generator_version())
    warn_unrecorded("the run was written by grantraj " + written_by +
                    ": the extension may differ from a longer run of this version");
  Checkpoint c = read_state(g, path);
  obs.read_elements(f, c.frames, path);
  return c;
}

}  // namespace grantraj::gen::run
