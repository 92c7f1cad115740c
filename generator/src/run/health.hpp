// Blow-up checks (run.hpp): non-finite values, an overlap above kBlowUpOverlap mean
// diameters, a grain faster than kBlowUpSpeed shear_rate L relative to the imposed flow.
#pragma once
#include <optional>
#include <string>

#include "grantraj/generator/contacts.hpp"
#include "grantraj/generator/forces.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen::run {

struct BlowUp {
  std::string what;
};

//! The first failed check, if any; `t` is the tally of the step's force evaluation over
//! `pairs`, r_max the largest radius.
std::optional<BlowUp> check_health(const PairList& pairs, const System& s, const ContactTally& t,
                                   const Scene& sc, double d_mean, double r_max);

//! v with `digits` significant digits (%g).
std::string fmt(double v, int digits);

}  // namespace grantraj::gen::run
