// Kinetic-theory comparison of measured self-diffusion (docs/physics.md g; the paper's
// eq. "dkt"): the radial distribution at contact g0(phi), the granular-gas
// self-diffusivity D_KT, the ratio xi = D_yy / D_KT, the empirical D ~ 0.05 gdot d^2,
// and the scaled tensors. Pure functions, no I/O; a state point outside a formula's
// domain (values read from data) is a DataError with a sentence a tool can show as is,
// and no where: the caller knows where the values came from.
//
// phi_c. Torquato's g0 diverges at random close packing, phi_RCP ~ 0.64 (Torquato,
// PRE 51, 3170 (1995); the paper's eq. "torq" uses the same value). The paper's
// phi_c = 0.587 is a different quantity: the limit of collisional flow for friction
// 0.5 (Berzi 2015), and the paper argues that a g0 singular there suits momentum and
// energy transfer but not mass transport, so it keeps 0.64 for D_KT. Every model
// therefore defaults to phi_c = 0.64 and takes it as a parameter: Chialvo-Sundaresan's
// correction is singular at the jamming fraction of the material, which depends on
// friction (pass e.g. 0.587 to use the collisional limit). For all models phi_c is also
// the end of the domain: no flowing state exists at or above it.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace grantraj::kt {

enum class G0Model {
  torquato,            //!< CS below phi_F = 0.49, g_f (phi_c - 0.49)/(phi_c - phi) above
  carnahan_starling,   //!< (1 - phi/2)/(1 - phi)^3
  chialvo_sundaresan,  //!< CS + 0.58 phi^2/(phi_c - phi)^(3/2)
};

inline constexpr double kFreezingFraction = 0.49;      //!< phi_F (Torquato)
inline constexpr double kRandomClosePacking = 0.64;    //!< default phi_c, see above
inline constexpr double kEmpiricalCoefficient = 0.05;  //!< D ~ k gdot d^2 (Utter & Behringer 2004)

//! "torquato", "carnahan-starling", "chialvo-sundaresan" (the --g0 spellings).
std::string model_name(G0Model model);

struct G0 {
  G0Model model = G0Model::torquato;
  double phi_c = kRandomClosePacking;  //!< singular point and end of the domain
};

//! Carnahan-Starling contact value, any 0 <= phi < 1 (no domain check beyond that).
double carnahan_starling(double phi);
//! g0(phi); throws for phi <= 0, phi >= phi_c, or phi_c outside (0.49, 1].
double g0(double phi, const G0& model = {});

//! A state point: solid fraction, normal restitution e_n, grain diameter d.
struct StatePoint {
  double phi = 0;
  double restitution = 1;
  double diameter = 1;
  G0 contact{};
};

//! D_KT = sqrt(pi) / (8 (1 + e)) * d / (phi g0(phi)) * sqrt(T), in the units of d sqrt(T).
//! Throws for e outside (0, 1], d <= 0, T <= 0, or phi outside g0's domain.
double kt_diffusivity(const StatePoint& s, double temperature);

//! A measured value with its standard error (NaN if unknown; propagates as NaN).
struct Estimate {
  double value = 0;
  double error = 0;
};

//! Row-major [3][3] tensor with its element-wise standard errors.
struct TensorEstimate {
  std::array<double, 9> value{};
  std::array<double, 9> error{};
  Estimate component(int i, int j) const { return {value[3 * i + j], error[3 * i + j]}; }
};

//! D_KT with the error from T alone: sigma = D_KT sigma_T / (2 T).
Estimate kt_diffusivity(const StatePoint& s, Estimate temperature);

//! xi = D_yy / D_KT(T). First order, D_yy and T independent, phi e d exact:
//! sigma_xi = sqrt(sigma_D^2 + (D_yy sigma_T / (2 T))^2) / D_KT
//! (i.e. (sigma_xi/xi)^2 = (sigma_D/D)^2 + (sigma_T/(2T))^2, without dividing by D_yy).
//! Not included: an uncertain phi adds about dphi/(phi_c - phi) relative near phi_c.
Estimate kt_ratio(Estimate d_yy, Estimate temperature, const StatePoint& s);

//! D / (gdot d^2), errors scaled alike (gdot and d exact). Uses |gdot|; throws if 0.
TensorEstimate over_shear_scale(const TensorEstimate& d, double shear_rate, double diameter);
//! D / (d sqrt(T)), sigma_ij = sqrt(sigma_Dij^2 + (D_ij sigma_T / (2 T))^2) / (d sqrt(T)).
TensorEstimate over_temperature_scale(const TensorEstimate& d, Estimate temperature, double diameter);

//! The empirical comparison: (tr D / 3) / (0.05 |gdot| d^2). The isotropic mean is the
//! scalar the scaling describes (the paper tests it on the trace); per-component ratios
//! are over_shear_scale / 0.05. Error: sqrt(sum sigma_ii^2) / 3 / (0.05 |gdot| d^2),
//! diagonal errors taken as independent.
Estimate empirical_ratio(const TensorEstimate& d, double shear_rate, double diameter);
//! The guard on it (a warning through grantraj::warn; returns whether it warned): outside
//! 0.1..10 the D, the rate or the diameter is not what the scaling compares (a mean flow
//! left in D, a wrong rate, units mixed).
bool check_empirical_ratio(double ratio);

//! Everything ktcompare reports for one state point (the functions above, together).
struct Comparison {
  double g0 = 0;
  Estimate d_kt, xi, empirical;
  TensorEstimate over_shear, over_temperature;
};
Comparison compare(const StatePoint& s, const TensorEstimate& d, Estimate temperature, double shear_rate);

//! Solid fraction of spheres in a cell: sum(pi d_i^3 / 6) / volume. Throws if volume <= 0.
double solid_fraction(const std::vector<double>& diameters, double volume);

}  // namespace grantraj::kt
