#include "grantraj/input_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "grantraj/error.hpp"

namespace grantraj {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool lower_triangular(const Eigen::Matrix3d& e) { return e(0, 1) == 0 && e(0, 2) == 0 && e(1, 2) == 0; }

}  // namespace

void require_restricted(const Box& box, size_t frame) {
  if (lower_triangular(box.edges)) return;
  const std::string where = "frame " + std::to_string(frame);
  if (lower_triangular(box.edges.transpose()))
    throw DataError("edges: the cell's edge vectors look like columns (a_y, a_z, b_z are not 0 but the transpose is "
                    "restricted); pass them as rows a, b, c: edges.transpose(0, 2, 1)",
                    where);
  throw DataError("edges: not a restricted cell (a = (Lx,0,0), b = (xy,Ly,0), c = (xz,yz,Lz), LAMMPS's form); rotate "
                  "it to that form first",
                  where);
}

void check_strain_history(const std::vector<Box>& boxes, const std::vector<double>& strain, int flow, int gradient) {
  const size_t t = std::min(boxes.size(), strain.size());
  for (size_t k = 0; k < t; ++k) {
    const Eigen::Matrix3d& e = boxes[k].edges;
    const double period = e(flow, flow), tilt = e(gradient, flow);
    const double n = (strain[k] * e(gradient, gradient) - tilt) / period;
    if (std::abs(n - std::round(n)) > 1e-5)
      throw DataError("strain: " + num(strain[k]) + " x L_gradient = " + num(strain[k] * e(gradient, gradient)) +
                          " is not the cell's tilt " + num(tilt) + " modulo L_flow = " + num(period) +
                          "; pass grantraj.strain_history(edges) or the strain of the same frames",
                      "frame " + std::to_string(k));
  }
  if (t < 3) return;
  std::vector<double> steps(t - 1);
  for (size_t k = 1; k < t; ++k) steps[k - 1] = strain[k] - strain[k - 1];
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t k = 1; k < t; ++k) {
    const Eigen::Matrix3d& e = boxes[k].edges;
    const double flip = e(flow, flow) / e(gradient, gradient);
    if (std::abs(steps[k - 1] - median) >= 0.5 * flip)
      throw DataError("strain: jumps by " + num(steps[k - 1]) + " between frames " + std::to_string(k - 1) + " and " +
                          std::to_string(k) + " (the median step is " + num(median) + ", a flip moves it by L_flow/" +
                          "L_gradient = " + num(flip) + "): not unwrapped across box flips; pass grantraj.strain_history(edges)",
                      "frame " + std::to_string(k));
  }
}

double cell_width(const Box& box, int axis) {
  const Eigen::Vector3d p = box.edges.row((axis + 1) % 3).transpose();
  const Eigen::Vector3d q = box.edges.row((axis + 2) % 3).transpose();
  return box.volume() / p.cross(q).norm();
}

}  // namespace grantraj
