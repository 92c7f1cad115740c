#include "checkpoint.hpp"

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/version.hpp"

namespace grantraj::gen::run {
namespace {

constexpr const char* kFormat = "grantraj generate checkpoint 1";

}  // namespace

std::string generator_version() { return std::string(kVersion) + " (" + kGitRevision + ")"; }

void write_state(hid_t loc, const Checkpoint& c) {
  h5::write_scalar<int64_t>(loc, "grains", static_cast<int64_t>(c.grains));
  h5::write_scalar<int64_t>(loc, "step", c.step);
  h5::write_scalar<int64_t>(loc, "frames", static_cast<int64_t>(c.frames));
  h5::write_scalar<int64_t>(loc, "last_frame_step", c.last_frame_step);
  h5::write_scalar<double>(loc, "packing_phi", c.packing.phi);
  h5::write_scalar<double>(loc, "packing_min_gap", c.packing.min_gap);
  h5::write_scalar<int64_t>(loc, "packing_stages", c.packing.stages);
  h5::write_scalar<int64_t>(loc, "packing_iterations", c.packing.iterations);
  h5::write_scalar<double>(loc, "packing_q6", c.packing.q6);
  const std::vector<uint8_t> engine(c.engine.begin(), c.engine.end());
  h5::write_dataset(loc, "engine_state", engine, {engine.size()});
}

Checkpoint read_state(hid_t loc, const std::string& where) {
  auto i64 = [&](const char* name) { return h5::read_dataset<int64_t>(loc, name).at(0); };
  auto f64 = [&](const char* name) { return h5::read_dataset<double>(loc, name).at(0); };
  Checkpoint c;
  c.grains = static_cast<size_t>(i64("grains"));
  c.step = i64("step");
  c.frames = static_cast<size_t>(i64("frames"));
  c.last_frame_step = i64("last_frame_step");
  c.packing.phi = f64("packing_phi");
  c.packing.min_gap = f64("packing_min_gap");
  c.packing.stages = static_cast<int>(i64("packing_stages"));
  c.packing.iterations = i64("packing_iterations");
  c.packing.q6 = f64("packing_q6");
  std::vector<hsize_t> dims;
  const std::vector<uint8_t> engine = h5::read_dataset<uint8_t>(loc, "engine_state", &dims);
  if (dims.size() != 1) throw DataError("corrupt engine state (engine_state)", where);
  c.engine.assign(engine.begin(), engine.end());
  return c;
}

void write_checkpoint(const std::string& path, const Scene& sc, const Checkpoint& c, const Observables& obs) {
  auto out = io::OutputDocument::create(path);  // until commit() the previous checkpoint stays
  const hid_t f = out.file();
  {
    h5::Handle root = h5::open_group(f, "/");
    h5::write_attr(root, "format", std::string(kFormat));
    h5::write_attr(root, "scene_hash", scene_hash(sc));
    h5::write_attr(root, "grantraj_version", generator_version());
  }
  h5::write_string(f, "scene", to_toml(sc));
  write_state(f, c);
  {
    h5::Handle g = h5::create_group(f, "observables");
    obs.write(g);
  }
  out.commit();
}

Checkpoint read_checkpoint(const std::string& path, const Scene& sc, Observables& obs) {
  auto in = io::InputDocument::open(path);
  const hid_t f = in.file();
  h5::Handle root = h5::open_group(f, "/");
  if (!h5::has_attr(root, "format") || h5::read_attr_string(root, "format") != kFormat)
    throw DataError("not a checkpoint of this version of grantraj generate", path);
  const std::string hash = h5::read_attr_string(root, "scene_hash");
  if (hash != scene_hash(sc))
    throw DataError(
        "the checkpoint is of another scene (hash " + hash + ", the scene's " + scene_hash(sc) +
            "): resume with the scene the run started with, or remove the checkpoint to start again",
        path);
  const std::string written_by = h5::read_attr_string(root, "grantraj_version");
  if (written_by != generator_version())
    warn_unrecorded("the checkpoint was written by grantraj " + written_by +
         ": the result may differ from an uninterrupted run of this version");
  Checkpoint c = read_state(f, path);
  h5::Handle g = h5::open_group(f, "observables");
  obs.read(g, c.frames, path);
  return c;
}

}  // namespace grantraj::gen::run
