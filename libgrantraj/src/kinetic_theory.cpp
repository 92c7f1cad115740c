#include "grantraj/kinetic_theory.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "grantraj/error.hpp"

namespace grantraj::kt {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

void check_restitution(double e) {
  if (!(e > 0 && e <= 1))
    throw DataError("restitution coefficient " + num(e) + " is outside (0, 1]");
}

void check_positive(double v, const char* what) {
  if (!(v > 0 && std::isfinite(v)))
    throw DataError(std::string(what) + " " + num(v) + " must be positive");
}

}  // namespace

std::string model_name(G0Model model) {
  switch (model) {
    case G0Model::torquato:
      return "torquato";
    case G0Model::carnahan_starling:
      return "carnahan-starling";
    case G0Model::chialvo_sundaresan:
      return "chialvo-sundaresan";
  }
  return "unknown";
}

double carnahan_starling(double phi) {
  const double q = 1 - phi;
  return (1 - phi / 2) / (q * q * q);
}

double g0(double phi, const G0& m) {
  if (!(m.phi_c > kFreezingFraction && m.phi_c <= 1))
    throw DataError("phi_c = " + num(m.phi_c) + " must lie in (0.49, 1]");
  if (!(phi > 0 && phi < m.phi_c))
    throw DataError("solid fraction " + num(phi) + " is outside (0, phi_c = " + num(m.phi_c) +
                    "): no flowing state there");
  switch (m.model) {
    case G0Model::carnahan_starling:
      return carnahan_starling(phi);
    case G0Model::torquato:
      // The prefactor is CS at freezing, not at phi: that keeps g0 continuous at 0.49
      // (the copy warned about in docs/physics.md g multiplies CS(phi)).
      if (phi < kFreezingFraction) return carnahan_starling(phi);
      return carnahan_starling(kFreezingFraction) * (m.phi_c - kFreezingFraction) / (m.phi_c - phi);
    case G0Model::chialvo_sundaresan: {
      const double gap = m.phi_c - phi;
      return carnahan_starling(phi) + 0.58 * phi * phi / (gap * std::sqrt(gap));
    }
  }
  throw std::invalid_argument("unknown g0 model");  // not an enumerator: the caller's bug
}

double kt_diffusivity(const StatePoint& s, double temperature) {
  check_restitution(s.restitution);
  check_positive(s.diameter, "grain diameter");
  check_positive(temperature, "granular temperature");
  const double g = g0(s.phi, s.contact);
  return std::sqrt(std::numbers::pi) / (8 * (1 + s.restitution)) * s.diameter / (s.phi * g) *
         std::sqrt(temperature);
}

Estimate kt_diffusivity(const StatePoint& s, Estimate t) {
  const double d = kt_diffusivity(s, t.value);
  return {d, d * t.error / (2 * t.value)};
}

Estimate kt_ratio(Estimate d_yy, Estimate t, const StatePoint& s) {
  const double dkt = kt_diffusivity(s, t.value);
  // D_KT ~ sqrt(T): d xi / d T = -xi / (2 T).
  return {d_yy.value / dkt, std::hypot(d_yy.error, d_yy.value * t.error / (2 * t.value)) / dkt};
}

TensorEstimate over_shear_scale(const TensorEstimate& d, double shear_rate, double diameter) {
  check_positive(std::abs(shear_rate), "shear rate magnitude");
  check_positive(diameter, "grain diameter");
  const double scale = std::abs(shear_rate) * diameter * diameter;
  TensorEstimate out;
  for (size_t k = 0; k < 9; ++k) {
    out.value[k] = d.value[k] / scale;
    out.error[k] = d.error[k] / scale;
  }
  return out;
}

TensorEstimate over_temperature_scale(const TensorEstimate& d, Estimate t, double diameter) {
  check_positive(t.value, "granular temperature");
  check_positive(diameter, "grain diameter");
  const double scale = diameter * std::sqrt(t.value);
  TensorEstimate out;
  for (size_t k = 0; k < 9; ++k) {
    out.value[k] = d.value[k] / scale;
    out.error[k] = std::hypot(d.error[k], d.value[k] * t.error / (2 * t.value)) / scale;
  }
  return out;
}

Estimate empirical_ratio(const TensorEstimate& d, double shear_rate, double diameter) {
  check_positive(std::abs(shear_rate), "shear rate magnitude");
  check_positive(diameter, "grain diameter");
  const double scale = kEmpiricalCoefficient * std::abs(shear_rate) * diameter * diameter;
  const double mean = (d.value[0] + d.value[4] + d.value[8]) / 3;
  const double err =
      std::sqrt(d.error[0] * d.error[0] + d.error[4] * d.error[4] + d.error[8] * d.error[8]) / 3;
  return {mean / scale, err / scale};
}

Comparison compare(const StatePoint& s, const TensorEstimate& d, Estimate temperature, double shear_rate) {
  Comparison c;
  c.g0 = g0(s.phi, s.contact);
  c.d_kt = kt_diffusivity(s, temperature);
  c.xi = kt_ratio(d.component(1, 1), temperature, s);
  c.empirical = empirical_ratio(d, shear_rate, s.diameter);
  c.over_shear = over_shear_scale(d, shear_rate, s.diameter);
  c.over_temperature = over_temperature_scale(d, temperature, s.diameter);
  return c;
}

double solid_fraction(const std::vector<double>& diameters, double volume) {
  check_positive(volume, "cell volume");
  double sum = 0;
  for (double x : diameters) sum += x * x * x;
  return std::numbers::pi / 6 * sum / volume;
}

bool check_empirical_ratio(double ratio) {
  if (!std::isfinite(ratio) || (ratio >= 0.1 && ratio <= 10)) return false;
  warn("(tr D/3)/(0.05 gdot d^2) = " + std::to_string(ratio) +
       " is outside 0.1..10: a mean flow left in D (is it removed?), a wrong shear rate or diameter, or units mixed");
  return true;
}

}  // namespace grantraj::kt
