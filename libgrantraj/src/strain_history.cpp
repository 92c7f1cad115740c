#include "grantraj/strain_history.hpp"

#include <cmath>
#include <numeric>

namespace grantraj {

void TiltTrack::add(double tilt, double period, std::optional<double> predicted_increment) {
  if (cumulative.empty()) {
    cumulative.push_back(tilt);
    flips.push_back(0);
    return;
  }
  const double prev = cumulative.back();
  int64_t n;
  if (predicted_increment) {
    n = std::llround((prev + *predicted_increment - tilt) / period);
  } else {
    const double prev_tilt = prev - static_cast<double>(flips.back()) * period;
    n = flips.back() + std::llround((prev_tilt - tilt) / period);
  }
  flips.push_back(n);
  cumulative.push_back(tilt + static_cast<double>(n) * period);
}

double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2) return std::nan("");
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  return sxx > 0 ? sxy / sxx : std::nan("");
}

std::vector<double> frame_rates(const std::vector<double>& times, const std::vector<double>& strain) {
  const size_t nf = strain.size();
  std::vector<double> rate;
  if (nf < 2 || times.size() != nf) return rate;
  rate.resize(nf);
  for (size_t k = 0; k < nf; ++k) {
    const size_t a = k == 0 ? 0 : k - 1, b = k == 0 ? 1 : k;
    rate[k] = (strain[b] - strain[a]) / (times[b] - times[a]);
  }
  return rate;
}

ShearHistory strain_history(const std::vector<Box>& boxes, const std::vector<double>& times,
                            std::optional<double> rate, int flow, int gradient) {
  ShearHistory sh;
  sh.flow_axis = flow;
  sh.gradient_axis = gradient;
  TiltTrack track;
  for (size_t k = 0; k < boxes.size(); ++k) {
    const Box& b = boxes[k];
    std::optional<double> predicted;
    if (rate && k > 0 && times.size() == boxes.size())
      predicted = *rate * b.edges(gradient, gradient) * (times[k] - times[k - 1]);
    track.add(b.edges(gradient, flow), b.edges(flow, flow), predicted);
  }
  sh.offset = track.cumulative;
  sh.flips = track.flips;
  sh.strain.resize(boxes.size());
  for (size_t k = 0; k < boxes.size(); ++k) sh.strain[k] = sh.offset[k] / boxes[k].edges(gradient, gradient);
  if (times.size() != boxes.size()) return sh;
  sh.rate = frame_rates(times, sh.strain);
  sh.nominal_rate = rate ? *rate : boxes.size() > 1 ? least_squares_slope(times, sh.strain) : 0.0;
  if (sh.rate.empty()) sh.rate.assign(boxes.size(), sh.nominal_rate);
  return sh;
}

}  // namespace grantraj
