// /parameters of a run's files: the scene (canonical text, hash, every field), the
// packing, the plan, and the names other tools read.
#pragma once
#include <hdf5.h>

#include <cstddef>

#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/plan.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen::run {

//! What a run knows of its grains once they exist (fresh or from a checkpoint).
struct RunFacts {
  size_t grains = 0;
  double mean_diameter = 0;
  PackingReport packing;
};

double mean_diameter(const System& s);

//! /parameters/scene and /parameters/generator.
void write_parameters(hid_t file, const Scene& sc, const RunFacts& facts, const Plan& plan);

}  // namespace grantraj::gen::run
