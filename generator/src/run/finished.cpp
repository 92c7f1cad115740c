#include "finished.hpp"

#include <memory>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/h5md.hpp"
#include "checkpoint.hpp"
#include "part_file.hpp"

namespace grantraj::gen::run {
namespace {

//! The trajectory (and the exact non-affine displacement) of every frame of `r`.
void copy_trajectory(const io::TrajectoryReader& r, hid_t out, const Scene& sc) {
  io::TrajectoryWriter w(out, r.properties(), fields_of(sc), kUnits);
  std::unique_ptr<io::ElementWriter> na;
  if (sc.record_nonaffine)
    na = std::make_unique<io::ElementWriter>(out, kNonaffine, H5T_NATIVE_DOUBLE, r.particles(), kUnits.length,
                                             io::Chunking{});
  copy_frames(r, r.frames(), sc.record_nonaffine,
              [&](const Frame& f, const io::ShearSample&, const std::vector<double>* u) {
                w.append(f);
                if (na) na->append(u->data());
              });
  ShearHistory h = r.shear();
  h.nominal_rate = sc.shear_rate;
  w.finish(h);
  if (na) {
    na->link_time(out);
    h5::Handle v = h5::open_dataset(out, std::string("/particles/all/") + kNonaffine + "/value");
    h5::write_attr(v, "description",
                   std::string("u(t) = x_u(t) - x_u(t0) - x shear_rate int (z_u - zlo) dt, integrated every "
                               "step (exact for the generator's stepping); t0 = the first frame. `unshear` "
                               "writes its quadrature from the frames as nonaffine_displacement"));
  }
}

//! The state at the end, for `generate --extend` (docs/file-format.md).
void write_end_state(hid_t out, const Scene& sc, const Checkpoint& end) {
  h5::Handle g = h5::create_group(h5::open_group(out, "/parameters/generator"), kEndState);
  h5::write_attr(g, "description",
                 std::string("the generator's state after the last step (engine image with the contacts' "
                             "tangential history, neighbour lists and box schedule; packing): `grantraj "
                             "generate --extend` continues from it, bit for bit, on the same kind of machine"));
  h5::write_attr(g, "grantraj_version", generator_version());
  h5::write_attr(g, "scene_hash", scene_hash(sc));
  write_state(g, end);
}

}  // namespace

void write_finished(const std::string& part, const std::string& output,
                    const std::function<void(io::OutputDocument&)>& commit, const Scene& sc,
                    const RunFacts& facts, const Plan& plan, const Observables& obs, int64_t rebuilds,
                    const Checkpoint& end) {
  auto in = io::InputDocument::open(part);
  io::TrajectoryReader r(in.file(), part);
  if (r.frames() != obs.rows())
    throw DataError("the in-progress file has " + std::to_string(r.frames()) + " frames, the run wrote " +
                        std::to_string(obs.rows()),
                    part);
  auto out = io::OutputDocument::create(output);
  copy_trajectory(r, out.file(), sc);
  write_parameters(out.file(), sc, facts, plan);
  obs.write_elements(out.file());
  h5::write_scalar<int64_t>(h5::open_group(out.file(), "/parameters/generator"), "neighbour_list_rebuilds",
                            rebuilds, "1");
  write_end_state(out.file(), sc, end);
  if (commit)
    commit(out);
  else
    out.commit();
}

}  // namespace grantraj::gen::run
