#include "host/transfer_function.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace gridlight {
namespace {

// Piecewise-linear value of a transfer-function table at u (points sorted by
// u; constant beyond the ends). after_step: at a step the later point holds
// (SPEC 6); otherwise the value approached from the left.
double tf_table_value(const std::vector<std::array<double, 2>>& pts, double u, bool after_step) {
  if (u < pts.front()[0] || (!after_step && u == pts.front()[0])) return pts.front()[1];
  size_t i = 0;
  for (size_t k = 0; k < pts.size(); ++k)
    if (after_step ? pts[k][0] <= u : pts[k][0] < u) i = k;
  if (i + 1 >= pts.size()) return pts[i][1];
  const double u0 = pts[i][0], u1 = pts[i + 1][0];
  return pts[i][1] + (u - u0) / (u1 - u0) * (pts[i + 1][1] - pts[i][1]);
}

using Table = std::vector<std::array<double, 2>>;

// The transfer function as four (u, value) tables: opacity, red, green, blue.
std::vector<Table> value_tables(const TransferFunctionSpec& tf) {
  std::vector<Table> tables(4);
  for (auto& p : tf.opacity) tables[0].push_back({p[0], p[1]});
  for (auto& p : tf.color)
    for (int ch = 0; ch < 3; ++ch) tables[size_t(1 + ch)].push_back({p[0], p[size_t(1 + ch)]});
  return tables;
}

}  // namespace

void build_preintegration(const TransferFunctionSpec& tf, double unit_distance, std::vector<float>& table) {
  // Pieces between consecutive breakpoints (0, 1, every point, and where the
  // opacity crosses the cap): opacity and colour linear on each.
  const double cap = 1 - GL_OPACITY_CAP_GAP;
  const std::vector<Table> tables = value_tables(tf);
  std::vector<double> br = {0.0, 1.0};
  for (auto& p : tf.opacity) br.push_back(p[0]);
  for (auto& p : tf.color) br.push_back(p[0]);
  for (size_t i = 0; i + 1 < tf.opacity.size(); ++i) {
    const double a0 = tf.opacity[i][1], a1 = tf.opacity[i + 1][1], u0 = tf.opacity[i][0], u1 = tf.opacity[i + 1][0];
    if ((a0 < cap) != (a1 < cap) && u1 > u0) br.push_back(u0 + (cap - a0) / (a1 - a0) * (u1 - u0));
  }
  std::sort(br.begin(), br.end());
  br.erase(std::unique(br.begin(), br.end()), br.end());
  br.erase(std::remove_if(br.begin(), br.end(), [](double u) { return u < 0 || u > 1; }), br.end());
  auto rho_of = [&](double a) { return -std::log(1 - std::min(a, cap)) / unit_distance; };
  // Value at u inside piece p (the value after a step at its left end).
  struct Piece {
    double u0, u1, v0[4], slope[4];
  };
  std::vector<Piece> pieces;
  for (size_t k = 0; k + 1 < br.size(); ++k) {
    Piece pc{br[k], br[k + 1], {}, {}};
    for (size_t t = 0; t < 4; ++t) {
      pc.v0[t] = tf_table_value(tables[t], br[k], true);
      pc.slope[t] = (tf_table_value(tables[t], br[k + 1], false) - pc.v0[t]) / (br[k + 1] - br[k]);
    }
    pieces.push_back(pc);
  }
  // rho and c rho at u in piece p.
  auto eval = [&](const Piece& pc, double u, double out[4], double c[3]) {
    const double du = u - pc.u0;
    const double rho = rho_of(pc.v0[0] + pc.slope[0] * du);
    out[0] = rho;
    for (int ch = 0; ch < 3; ++ch) {
      c[ch] = pc.v0[1 + ch] + pc.slope[1 + ch] * du;
      out[1 + ch] = c[ch] * rho;
    }
  };
  // Gauss-Legendre, 8 points on [0, 1]: rho is smooth inside a piece.
  static const double gx[8] = {0.01985507175123188, 0.10166676129318664, 0.2372337950418355, 0.4082826787521751,
                               0.5917173212478249,  0.7627662049581645,  0.8983332387068134, 0.9801449282487681};
  static const double gw[8] = {0.05061426814518813, 0.11119051722668724, 0.15685332293894363, 0.18134189168918100,
                               0.18134189168918100, 0.15685332293894363, 0.11119051722668724, 0.05061426814518813};
  const int G = GL_PREINT_CELLS;
  table.assign(size_t(G + 1) * GL_PREINT_STRIDE, 0.0f);
  double acc[4] = {0, 0, 0, 0};
  size_t p = 0;
  for (int e = 0; e <= G; ++e) {
    const double u = double(e) / G;
    if (e > 0) {
      // Integrate over [u_prev, u] piece by piece.
      const double ua = double(e - 1) / G;
      for (size_t q = p; q < pieces.size() && pieces[q].u0 < u; ++q) {
        const double lo = std::max(ua, pieces[q].u0), hi = std::min(u, pieces[q].u1);
        if (hi <= lo) continue;
        for (int g = 0; g < 8; ++g) {
          double v[4], c[3];
          eval(pieces[q], lo + (hi - lo) * gx[g], v, c);
          for (int t = 0; t < 4; ++t) acc[t] += (hi - lo) * gw[g] * v[t];
        }
      }
      while (p + 1 < pieces.size() && pieces[p].u1 <= u) ++p;
    }
    double v[4], c[3];
    eval(pieces[p], std::min(u, pieces[p].u1), v, c);
    float* row = table.data() + size_t(e) * GL_PREINT_STRIDE;
    for (int t = 0; t < 4; ++t) {
      const float hi = float(acc[t]);
      row[t] = hi;
      row[4 + t] = float(acc[t] - double(hi));
      row[8 + t] = float(v[t]);
    }
    for (int ch = 0; ch < 3; ++ch) row[12 + ch] = float(c[ch]);
    row[15] = row[8]; // rho again, after c: the kernel reads c and rho as one four-wide row
  }
}

void build_knots(const TransferFunctionSpec& tf, std::vector<float>& knots, std::vector<int>& grid) {
  const std::vector<Table> tables = value_tables(tf);
  std::vector<double> us = {0.0};
  for (auto& p : tf.opacity) us.push_back(p[0]);
  for (auto& p : tf.color) us.push_back(p[0]);
  std::sort(us.begin(), us.end());
  us.erase(std::unique(us.begin(), us.end()), us.end());
  while (!us.empty() && us.back() > 1) us.pop_back();
  knots.clear();
  for (size_t k = 0; k < us.size(); ++k) {
    knots.push_back(float(us[k]));
    for (const Table& t : tables) {
      const double v0 = tf_table_value(t, us[k], true);
      double slope = 0;
      if (k + 1 < us.size()) slope = (tf_table_value(t, us[k + 1], false) - v0) / (us[k + 1] - us[k]);
      knots.push_back(float(v0));
      knots.push_back(float(slope));
    }
  }
  const size_t n = us.size();
  grid.clear();
  for (int cells = 64; cells <= 4096; cells *= 2) {
    bool ok = true;
    std::vector<int> inside(size_t(cells), 0);
    for (size_t k = 0; k < n && ok; ++k) {
      const float u = knots[k * GL_KNOT_STRIDE];
      const float c = u * float(cells);
      if (c == std::floor(c)) continue;  // on a cell boundary: the index has it
      ok = ++inside[size_t(std::min(int(c), cells - 1))] <= 1;
    }
    if (!ok) continue;
    grid.resize(size_t(cells));
    for (int g = 0; g < cells; ++g) {
      const float lo = float(g) / float(cells);
      int i = 0;
      for (size_t k = 0; k < n; ++k)
        if (knots[k * GL_KNOT_STRIDE] <= lo) i = int(k);
      grid[size_t(g)] = i;
    }
    return;
  }
}

void DeviceTransferFunction::set(ClQueue& q, const TransferFunctionSpec& tf, const ScalarExtent& extent, GlFrame& fr,
                                 std::string* warning) {
  const double r0 = tf.range_auto ? extent.min : tf.range[0], r1 = tf.range_auto ? extent.max : tf.range[1];
  std::string zero_width;
  if (!(r1 > r0))
    zero_width = std::string("transfer_function.range: ") +
               (tf.range_auto ? "the scalar is constant over the live nodes" : "the range has zero width") + " (" +
               std::to_string(r0) + "): u = 0 everywhere";
  const double unit = tf.unit_distance_auto ? extent.diagonal / 100 : tf.unit_distance;
  if (!(unit > 0))
    throw InputError("transfer_function.unit_distance: the live nodes span no volume (auto unit distance is 0)");
  if (tf.color.size() > GL_MAX_TF_POINTS || tf.opacity.size() > GL_MAX_TF_POINTS)
    throw InputError("transfer_function: more than " + std::to_string(GL_MAX_TF_POINTS) + " points");
  std::vector<float> tf_color, tf_opacity;
  for (auto& p : tf.color) tf_color.insert(tf_color.end(), {float(p[0]), float(p[1]), float(p[2]), float(p[3])});
  for (auto& p : tf.opacity) tf_opacity.insert(tf_opacity.end(), {float(p[0]), float(p[1])});
  std::vector<float> knots;
  std::vector<int> grid;
  build_knots(tf, knots, grid);
  // A short table padded to GL_TF_SELECT_KNOTS knots above every u (never
  // selected): the kernels then select a knot's fields instead of gathering
  // them (kernels/composite.h, tf_fast_select).
  for (size_t k = knots.size() / GL_KNOT_STRIDE; k < GL_TF_SELECT_KNOTS; ++k) {
    knots.push_back(2.0f);
    knots.insert(knots.end(), GL_KNOT_STRIDE - 1, 0.0f);
  }
  const int n_knots = int(knots.size() / GL_KNOT_STRIDE), tf_grid = int(grid.size());
  // The preintegrated model's table follows the knots (kernels/shared/frame.h).
  std::vector<float> preint;
  build_preintegration(tf, unit, preint);
  knots.insert(knots.end(), preint.begin(), preint.end());
  if (grid.empty()) grid.push_back(0);
  // Every buffer first, then the frame fields: a failed upload changes nothing.
  DeviceBuffer<cl_float> color(q, tf_color, "transfer function colours", CL_MEM_READ_ONLY);
  DeviceBuffer<cl_float> opacity(q, tf_opacity, "transfer function opacities", CL_MEM_READ_ONLY);
  DeviceBuffer<cl_float> knot_table(q, knots, "transfer function knots", CL_MEM_READ_ONLY);
  DeviceBuffer<cl_int> knot_index(q, grid, "transfer function knot index", CL_MEM_READ_ONLY);
  color_ = std::move(color);
  opacity_ = std::move(opacity);
  knots_ = std::move(knot_table);
  knot_grid_ = std::move(knot_index);
  fr.inv_unit_distance = float(1.0 / unit);
  fr.range0 = float(r0);
  fr.inv_range = r1 > r0 ? float(1.0 / (r1 - r0)) : 0.0f;
  fr.n_color = int(tf.color.size());
  fr.n_opacity = int(tf.opacity.size());
  fr.n_knots = n_knots;
  fr.tf_grid = tf_grid;
  *warning = zero_width;
}

void set_compositing(const std::string& model, double termination, int quadrature, GlFrame& fr) {
  if (model != "averaged" && model != "exact" && model != "preintegrated")
    throw InputError("render.optical_model: must be preintegrated, averaged or exact, found " + model);
  fr.termination = float(termination);
  fr.optical_model = model == "exact" ? GL_MODEL_EXACT : model == "preintegrated" ? GL_MODEL_PREINTEGRATED : GL_MODEL_AVERAGED;
  fr.quadrature = quadrature;
}

}  // namespace gridlight
