#pragma once
// The transfer function on the device (SPEC 6): the colour and opacity point
// tables (exact model), the averaged model's merged knot table with its
// uniform index, and the frame fields that say how to read them.
#include <string>
#include <vector>

#include "host/cl_runtime.h"
#include "host/shared_types.h"
#include "gridlight/scene.h"

namespace gridlight {

// The averaged model's merged knot table (GL_KNOT_STRIDE floats per knot:
// u, then value and slope of opacity, red, green, blue) and a uniform index
// over u in [0, 1] with at most one knot inside each cell (empty: the kernel
// searches linearly).
void build_knots(const TransferFunctionSpec& tf, std::vector<float>& knots, std::vector<int>& grid);

// The preintegrated model's table (kernels/shared/frame.h: GL_PREINT_CELLS + 1
// points of GL_PREINT_STRIDE floats): R and K integrated in double precision
// piece by piece, rho, c rho and c at each point.
void build_preintegration(const TransferFunctionSpec& tf, double unit_distance, std::vector<float>& table);

// What "auto" range and unit distance resolve against: the selected scalar's
// finite range over live nodes and the live nodes' bounding-box diagonal.
struct ScalarExtent {
  double min = 0, max = 0, diagonal = 0;
};

class DeviceTransferFunction {
 public:
  // Validates and uploads tf; sets fr's unit distance, range and table
  // fields. Throws InputError naming transfer_function.* keys. *warning is
  // set (else cleared) when the range has zero width.
  void set(ClQueue& q, const TransferFunctionSpec& tf, const ScalarExtent& extent, GlFrame& fr, std::string* warning);

  const DeviceBuffer<cl_float>& color() const { return color_; }
  const DeviceBuffer<cl_float>& opacity() const { return opacity_; }
  const DeviceBuffer<cl_float>& knots() const { return knots_; }
  const DeviceBuffer<cl_int>& knot_grid() const { return knot_grid_; }

 private:
  DeviceBuffer<cl_float> color_, opacity_, knots_;
  DeviceBuffer<cl_int> knot_grid_;
};

// SPEC 6's optical model and termination, and the exact model's quadrature
// (Gauss-Legendre points per sub-interval: 2, 4 or 8), into fr. Throws
// InputError naming render.optical_model.
void set_compositing(const std::string& optical_model, double termination, int quadrature, GlFrame& fr);

}  // namespace gridlight
