#include "grantraj/image_flags.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "grantraj/error.hpp"

namespace grantraj {

void ImageRebuilder::add(const Box& box, const double* x, int32_t* image) {
  const std::string where = "frame " + std::to_string(frames_);
  // The cell as an integer recombination R of the followed lattice basis (R = 1 but at flips).
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (frames_ > 0) {
    r = (box.edges * basis_.inverse()).array().round().matrix();
    if (std::abs(std::abs(r.determinant()) - 1.0) > 1e-9)
      throw DataError("the cell changed by more than half a lattice vector since the previous frame: frames too far "
                      "apart to rebuild image flags",
                      where);
  }
  const Eigen::Matrix3d r_inv = r.inverse().array().round().matrix();
  const Eigen::Matrix3d basis = r_inv * box.edges;
  const Eigen::Matrix3d inv = basis.inverse();
  s_.resize(3 * n_);
  for (size_t i = 0; i < n_; ++i) {
    const Eigen::RowVector3d f = (Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]) - box.origin).transpose() * inv;
    Eigen::RowVector3d n = Eigen::RowVector3d::Zero();
    if (frames_ > 0)
      for (int d = 0; d < 3; ++d) {
        const double prev = s_[3 * i + d];
        n[d] = std::round(prev - f[d]);
        const double step = f[d] + n[d] - prev;
        if (std::abs(step) > kMaxStep) {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.3g", std::abs(step));
          throw DataError("grain " + std::to_string(i) + " moved " + buf + " of the cell along edge " + "abc"[d] +
                              " since the previous frame, more than " + std::to_string(kMaxStep).substr(0, 4) +
                              ": frames too far apart to rebuild image flags by minimum image (pass image=)",
                          where);
        }
      }
    for (int d = 0; d < 3; ++d) s_[3 * i + d] = f[d] + n[d];
    const Eigen::RowVector3d im = n * r_inv;  // im . edges = n . basis, edges = r . basis
    for (int d = 0; d < 3; ++d) image[3 * i + d] = static_cast<int32_t>(std::lround(im[d]));
  }
  basis_ = basis;
  ++frames_;
}

}  // namespace grantraj
