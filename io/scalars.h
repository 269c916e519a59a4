#pragma once
// Derived scalars of SPEC 2 from Q variables, and function-file scalars.
#include <string>
#include <vector>

#include "io/grid.h"

namespace gridlight {

// Names a Q file offers: density, momentum_x, momentum_y, momentum_z, energy,
// velocity_magnitude, pressure, mach. A function file offers f0, f1, ...
std::vector<std::string> scalar_names(const Solution& solution);

// One value per node of block `block`. Throws InputError naming the scalar
// when it is unknown (listing the valid names).
std::vector<double> derive_scalar(const Solution& solution, size_t block, const std::string& name,
                                  double gamma = 1.4);

}  // namespace gridlight
