// The view-sort building blocks against host references: the exclusive scan
// (host/scan, kernels/scan.cl), the task order (host/task_order,
// kernels/task_order.cl), the view transform (kernels/transform.cl) and the
// bucket sort itself (host/view_sort, kernels/view_sort.cl: count, scan, fill).
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "host/cl_runtime.h"
#include "host/grid_setup.h"
#include "host/scan.h"
#include "host/shared_types.h"
#include "host/structured_faces.h"
#include "host/task_order.h"
#include "host/view_sort.h"
#include "kernel_test_util.h"

using namespace gridlight;

// ---------------------------------------------------------------------------
// exclusive_scan

class ScanKernel : public ::testing::TestWithParam<size_t> {};

TEST_P(ScanKernel, MatchesStdExclusiveScan) {
  ClQueue& rt = test::queue();
  const size_t n = GetParam();
  const unsigned seed = 1234u + unsigned(n);
  SCOPED_TRACE("n = " + std::to_string(n) + ", seed = " + std::to_string(seed));
  std::mt19937 gen(seed);
  std::uniform_int_distribution<uint32_t> dist(0, 1000);  // sums stay below 2^32 for n <= 2^22
  std::vector<uint32_t> host(n);
  for (auto& v : host) v = dist(gen);
  std::vector<uint32_t> want(n);
  std::exclusive_scan(host.begin(), host.end(), want.begin(), uint32_t(0));

  DeviceBuffer<uint32_t> in(rt, host, "scan input");
  DeviceBuffer<uint32_t> out(rt, n, "scan output");
  out.fill(rt, 0xdeadbeefu, "scan output");
  exclusive_scan(rt, in, out, n);
  std::vector<uint32_t> got = out.download(rt, "scan output");
  size_t bad = 0, first = n;
  for (size_t i = 0; i < n; ++i)
    if (got[i] != want[i] && bad++ == 0) first = i;
  EXPECT_EQ(bad, 0u) << "first mismatch at " << first << ": got " << (first < n ? got[first] : 0) << ", want "
                     << (first < n ? want[first] : 0);
  EXPECT_EQ(in.download(rt, "scan input"), host) << "the input must stay untouched";
}

INSTANTIATE_TEST_SUITE_P(, ScanKernel,
                         ::testing::Values(size_t(1), size_t(255), size_t(256), size_t(257), size_t(100000),
                                           size_t(1) << 20));

TEST(ScanKernelWrap, LargeValuesWrapModulo2To32LikeTheHost) {
  ClQueue& rt = test::queue();
  const size_t n = 3000;
  std::mt19937 gen(77);
  std::vector<uint32_t> host(n);
  for (auto& v : host) v = uint32_t(gen());
  std::vector<uint32_t> want(n);
  std::exclusive_scan(host.begin(), host.end(), want.begin(), uint32_t(0));
  DeviceBuffer<uint32_t> in(rt, host, "scan input");
  DeviceBuffer<uint32_t> out(rt, n, "scan output");
  exclusive_scan(rt, in, out, n);
  EXPECT_EQ(out.download(rt, "scan output"), want);
}

// ---------------------------------------------------------------------------
// order_tasks

namespace {

std::vector<uint32_t> host_order(const std::vector<uint32_t>& counts) {
  std::vector<uint32_t> order(counts.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return counts[a] != counts[b] ? counts[a] > counts[b] : a < b;
  });
  return order;
}

std::vector<uint32_t> device_order(const std::vector<uint32_t>& counts) {
  ClQueue& rt = test::queue();
  DeviceBuffer<uint32_t> c(rt, counts, "tile counts");
  DeviceBuffer<uint32_t> order(rt, counts.size(), "task order");
  order.fill(rt, 0xffffffffu, "task order");
  order_tasks(rt, c, counts.size(), order);
  return order.download(rt, "task order");
}

}  // namespace

class TaskOrderKernel : public ::testing::TestWithParam<size_t> {};

TEST_P(TaskOrderKernel, CountDescendingThenIndexAscending) {
  const size_t n = GetParam();
  const unsigned seed = 99u + unsigned(n);
  SCOPED_TRACE("n = " + std::to_string(n) + ", seed = " + std::to_string(seed));
  std::mt19937 gen(seed);
  std::uniform_int_distribution<uint32_t> few(0, 5);  // many ties
  std::vector<uint32_t> counts(n);
  for (auto& c : counts) c = few(gen);
  EXPECT_EQ(device_order(counts), host_order(counts));
}

INSTANTIATE_TEST_SUITE_P(, TaskOrderKernel,
                         ::testing::Values(size_t(1), size_t(7), size_t(4096), size_t(5000)));

TEST(TaskOrderKernelEdges, AllEqualAndExtremeCounts) {
  // All ties: the identity order.
  std::vector<uint32_t> same(4097, 3u);
  EXPECT_EQ(device_order(same), host_order(same));
  // Zero and the largest count, mixed with ordinary values.
  std::mt19937 gen(5);
  std::vector<uint32_t> extreme(1000);
  for (auto& c : extreme) {
    const uint32_t r = gen() % 4;
    c = r == 0 ? 0u : r == 1 ? 0xffffffffu : r == 2 ? 0xfffffffeu : gen();
  }
  EXPECT_EQ(device_order(extreme), host_order(extreme));
}

// ---------------------------------------------------------------------------
// transform_nodes

namespace {

// A random orthonormal right-handed frame (u, v, w).
void random_frame(std::mt19937& gen, double u[3], double v[3], double w[3]) {
  std::normal_distribution<double> nd;
  double a[3] = {nd(gen), nd(gen), nd(gen)}, b[3] = {nd(gen), nd(gen), nd(gen)};
  auto normalize = [](double* p) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int i = 0; i < 3; ++i) p[i] /= l;
  };
  normalize(a);
  const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  for (int i = 0; i < 3; ++i) b[i] -= d * a[i];
  normalize(b);
  for (int i = 0; i < 3; ++i) {
    u[i] = a[i];
    v[i] = b[i];
  }
  w[0] = u[1] * v[2] - u[2] * v[1];
  w[1] = u[2] * v[0] - u[0] * v[2];
  w[2] = u[0] * v[1] - u[1] * v[0];
}

template <class Real>
void check_transform(bool perspective) {
  ClQueue& rt = test::queue();
  const bool dbl = std::is_same<Real, double>::value;
  const std::string options = std::string(perspective ? "-DGL_PERSPECTIVE" : "") + (dbl ? " -DGL_DOUBLE" : "");
  const unsigned seed = 4242u + (perspective ? 1 : 0) + (dbl ? 2 : 0);
  SCOPED_TRACE("options '" + options + "', seed " + std::to_string(seed));
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> pos(-10, 10), off(-50, 50);
  double u[3], v[3], w[3];
  random_frame(gen, u, v, w);
  // The view struct (kernels/shared/view.h), filled field by field; the
  // expectations below read the same named values. scale[0] != scale[1] so a
  // swapped field shows.
  typename std::conditional<std::is_same<Real, double>::value, GlViewD, GlViewF>::type view{};
  for (int a = 0; a < 3; ++a) {
    view.u[a] = Real(u[a]);
    view.v[a] = Real(v[a]);
    view.w[a] = Real(w[a]);
    view.centre[a] = Real(off(gen));
  }
  view.scale[0] = Real(23.75);
  view.scale[1] = Real(19.125);
  view.origin[0] = Real(256.5);
  view.origin[1] = Real(192.25);
  const double* basis[3] = {u, v, w};
  const size_t n = 1003;  // not a multiple of the work-group size
  std::vector<Real> in(4 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) in[4 * i + c] = Real(pos(gen));
    in[4 * i + 3] = Real(pos(gen) * 0.1);
  }
  DeviceBuffer<Real> d_in(rt, in, "transform input");
  const size_t guard = 4 * 64;  // entries past the end that must stay untouched
  DeviceBuffer<Real> d_out(rt, 4 * n + guard, "transform output");
  const Real sentinel = Real(-12345.5);
  d_out.fill(rt, sentinel, "transform output");
  cl::Kernel k = rt.runtime().kernel("transform", "transform_nodes", options);
  set_arg(k, 0, d_in, "transform_nodes");
  set_arg(k, 1, d_out, "transform_nodes");
  set_arg(k, 2, cl_uint(n), "transform_nodes");
  set_arg(k, 3, view, "transform_nodes");
  run_1d(rt, k, n, 64, "transform_nodes");  // global rounds up past n: the kernel must guard
  cl_check(rt.queue().finish(), "clFinish", "transform_nodes");
  std::vector<Real> out = d_out.download(rt, "transform output");

  const double eps = std::numeric_limits<Real>::epsilon();
  size_t bad = 0;
  for (size_t i = 0; i < n && bad < 10; ++i) {
    const double x = in[4 * i], y = in[4 * i + 1], z = in[4 * i + 2];
    double c[3], mag[3];
    for (int a = 0; a < 3; ++a) {
      const double ba[3] = {double(Real(basis[a][0])), double(Real(basis[a][1])), double(Real(basis[a][2]))};
      c[a] = x * ba[0] + y * ba[1] + z * ba[2];
      mag[a] = std::abs(x * ba[0]) + std::abs(y * ba[1]) + std::abs(z * ba[2]);
    }
    double want[3], tol[3];
    if (perspective) {
      for (int a = 0; a < 3; ++a) {
        want[a] = c[a] + double(view.centre[a]);
        tol[a] = 8 * eps * (mag[a] + std::abs(double(view.centre[a])));
      }
    } else {
      for (int a = 0; a < 2; ++a) {
        const double sc = view.scale[a], org = view.origin[a], cen = view.centre[a];
        want[a] = (c[a] + cen) * sc + org;
        tol[a] = 8 * eps * ((mag[a] + std::abs(cen)) * sc + std::abs(org));
      }
      want[2] = -c[2];  // depth from the plane through the data centre
      tol[2] = 8 * eps * mag[2];
    }
    for (int a = 0; a < 3; ++a) {
      const double got = out[4 * i + size_t(a)];
      if (!(std::abs(got - want[a]) <= tol[a])) {
        ++bad;
        ADD_FAILURE() << "node " << i << " component " << a << ": got " << got << ", want " << want[a]
                      << " (tolerance " << tol[a] << ")";
      }
    }
    EXPECT_EQ(std::memcmp(&out[4 * i + 3], &in[4 * i + 3], sizeof(Real)), 0) << "scalar passes through, node " << i;
  }
  for (size_t i = 4 * n; i < out.size(); ++i) ASSERT_EQ(out[i], sentinel) << "wrote past node n - 1 at entry " << i;
}

}  // namespace

TEST(TransformKernel, OrthographicMatchesHostDouble) { check_transform<float>(false); }
TEST(TransformKernel, PerspectiveMatchesHostDouble) { check_transform<float>(true); }
TEST(TransformKernel, DoublePrecisionMatchesHostDouble) {
  if (!test::runtime().info().fp64) GTEST_SKIP() << "device has no fp64";
  check_transform<double>(false);
  check_transform<double>(true);
}

// ---------------------------------------------------------------------------
// ViewSort (view_sort_count + exclusive_scan + view_sort_fill), driven as the
// renderer drives it, against a brute-force host rule.

namespace {

struct SortConfig {
  int width, height, tile, q;
  bool perspective = false;
  // the count and order passes' stripes (host/view_sort.h): the default
  // gives these small grids one; 1 gives one per chunk
  uint32_t min_stripe_chunks = ViewSort::kStripeChunks;
};

// Nodes as transform.cl writes them, built by hand (not by transform.cl):
// orthographic (X, Y, dz, s) in image-plane pixels; perspective (cu, cv, cw,
// s) in camera coordinates chosen so that each node projects to its wanted
// (X, Y). `screen` keeps the wanted (X, Y) and cw of every node for the host.
struct Synthetic {
  StructuredGrid grid;
  std::vector<float> nodes;
  std::vector<std::array<double, 3>> screen;  // X, Y, cw (cw: 0 unused in orthographic)
  float persp_w = 0.9f, persp_h = 0.7f;
};

// Keeps every coordinate at least 0.05 sample away from a sample centre, so
// the kernel's 1/64-sample safety margin (and float rounding of the
// perspective projection) cannot change which samples a box holds and the
// host rule below is exact.
double away_from_samples(double c, int q) {
  const double t = c * q - 0.5;
  if (std::abs(t - std::round(t)) < 0.05) return c + 0.1 / q;
  return c;
}

Synthetic make_synthetic(const SortConfig& cfg, unsigned seed) {
  Synthetic s;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> jitter(-1.2, 1.2);
  const double W = cfg.width, H = cfg.height;
  // place(i, j, k, X, Y, cw): the node's wanted screen position and (perspective) depth.
  auto add_block = [&](int ni, int nj, int nk, auto&& place) {
    StructuredBlock b;
    b.ni = ni;
    b.nj = nj;
    b.nk = nk;
    for (int k = 0; k < nk; ++k)
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i) {
          double X, Y, cw = -4.0 - k;
          place(i, j, k, X, Y, cw);
          X = away_from_samples(X, cfg.q);
          Y = away_from_samples(Y, cfg.q);
          if (cfg.perspective) {
            // X = (cu / -cw / persp_w + 1/2) W, likewise Y.
            s.nodes.push_back(float((X / W - 0.5) * s.persp_w * -cw));
            s.nodes.push_back(float((Y / H - 0.5) * s.persp_h * -cw));
            s.nodes.push_back(float(cw));
          } else {
            s.nodes.push_back(float(X));
            s.nodes.push_back(float(Y));
            s.nodes.push_back(float(k));  // dz: unused by the sort
          }
          s.nodes.push_back(0.0f);
          s.screen.push_back({X, Y, cfg.perspective ? cw : 0.0});
          b.x.push_back(i);
          b.y.push_back(j);
          b.z.push_back(k);
        }
    s.grid.blocks.push_back(std::move(b));
  };
  // Block 0: a sheared, jittered lattice that spills over the right and
  // bottom edges of the image; faces from under one sample to several tiles.
  add_block(8, 7, 4, [&](int i, int j, int k, double& X, double& Y, double&) {
    X = 2.0 + i * (W / 6.3) + 1.3 * k + jitter(gen);
    Y = -4.0 + j * (H / 5.4) + 0.9 * k + jitter(gen);
  });
  // Some blanked nodes give faces of kind NONE (neither counted nor culled).
  StructuredBlock& b0 = s.grid.blocks[0];
  b0.iblank.assign(size_t(b0.node_count()), 1);
  b0.iblank[size_t(b0.node_index(3, 3, 1))] = 0;
  b0.iblank[size_t(b0.node_index(5, 2, 2))] = 0;
  // Block 1: inside the image but between sample centres in x: every face
  // culled for holding no sample.
  const double gap_x = (10 + 0.5) / cfg.q + 0.1 / cfg.q;  // just right of sample column 10
  add_block(3, 3, 3, [&](int i, int j, int k, double& X, double& Y, double&) {
    X = gap_x + 0.1 * i / cfg.q + 0.01 * k;
    Y = 5.0 + 2.0 * j + 0.3 * k;
  });
  // Block 2: entirely left of the image.
  add_block(3, 2, 2, [&](int i, int j, int, double& X, double& Y, double&) {
    X = -30.0 + 4 * i;
    Y = 3.0 + 5 * j;
  });
  // Block 3: entirely above the image; in perspective, behind the eye (its
  // projection is mirrored, and rays' lines still cross it there).
  add_block(2, 3, 2, [&](int i, int j, int k, double& X, double& Y, double& cw) {
    X = 5.0 + 4 * i;
    Y = H + 2.0 + 5 * j;
    cw = 3.0 + k;
  });
  // Block 4: covers the whole image and more (every tile).
  add_block(2, 2, 2, [&](int i, int j, int, double& X, double& Y, double&) {
    X = -7.0 + i * (W + 14);
    Y = -7.0 + j * (H + 14);
  });
  // Block 5: in perspective, straddling the eye plane (k = 0 in front, k = 1
  // behind): unbounded projection, every tile. A small box otherwise.
  add_block(2, 2, 2, [&](int i, int j, int k, double& X, double& Y, double& cw) {
    X = 3.0 + 2 * i;
    Y = 3.0 + 2 * j;
    cw = k == 0 ? -2.0 : 2.0;
  });
  return s;
}

// The documented rule, by brute force over every sample: a face goes to
// every tile holding a sample centre inside its screen box (perspective: the
// box of its projected nodes; a face with nodes on both sides of the eye
// plane goes to every tile). Samples sit at ((index + 0.5) / q) pixels, y
// measured up from the bottom edge (row r from the top is at H - (r + 0.5) / q).
//
// A face whose box holds at most GL_EXACT_CULL_SAMPLES samples (and does not
// straddle) must also cover one: culled when every one of them lies outside
// both its triangles (v0 v1 v2, v0 v2 v3) by a clear margin, kept when one
// lies clearly inside; a face with a sample near an edge may go either way
// (`either`: the kernel's tolerance decides) and the check takes the
// kernel's answer for it.
struct HostSort {
  std::vector<std::set<uint32_t>> buckets;  // per tile
  std::map<uint32_t, std::array<int, 4>> rects;  // per face in image: tile x0, y0, x1, y1
  uint64_t in_image = 0, culled = 0, references = 0, straddling = 0;
  uint64_t culled_uncovered = 0;  // culled although its box holds a sample
  std::set<uint32_t> either;      // in the image, but the kernel may cull it
  std::map<uint32_t, std::map<uint32_t, uint32_t>> box_samples;  // per face in image: per tile, samples of its box
};

// +1: point (x, y) clearly inside triangle a b c (image plane), -1 clearly
// outside, 0 near an edge.
int host_inside(const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c,
                double x, double y) {
  const std::array<double, 3>* P[3] = {&a, &b, &c};
  bool all_pos = true, all_neg = true, some_pos = false, some_neg = false;
  for (int k = 0; k < 3; ++k) {
    const auto& p0 = *P[k];
    const auto& p1 = *P[(k + 1) % 3];
    const double dx = p1[0] - p0[0], dy = p1[1] - p0[1], qx = x - p0[0], qy = y - p0[1];
    const double e = dx * qy - dy * qx;
    const double m = 1e-2 * (std::fabs(dx) + std::fabs(dy)) * (std::fabs(qx) + std::fabs(qy) + 1.0);
    all_pos = all_pos && e > m;
    all_neg = all_neg && e < -m;
    some_pos = some_pos || e > m;
    some_neg = some_neg || e < -m;
  }
  if (all_pos || all_neg) return 1;
  return some_pos && some_neg ? -1 : 0;
}

// A packed tile rectangle (kernels/view_sort.cl): x0, y0, x1, y1.
std::array<int, 4> unpack(const cl_uint2& p) {
  return {int(p.s[0] & 0xffffu), int(p.s[0] >> 16), int(p.s[1] & 0xffffu), int(p.s[1] >> 16)};
}

HostSort host_sort(const SortConfig& cfg, const std::vector<GlFace>& faces, const Synthetic& syn) {
  const int q = cfg.q, tiles_x = (cfg.width + cfg.tile - 1) / cfg.tile, tiles_y = (cfg.height + cfg.tile - 1) / cfg.tile;
  const int ts = cfg.tile * q;
  HostSort h;
  h.buckets.resize(size_t(tiles_x) * size_t(tiles_y));
  for (uint32_t f = 0; f < faces.size(); ++f) {
    if (GL_META_KIND(faces[f].meta) == GL_FACE_NONE) continue;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    bool front = false, back = false;
    for (int c = 0; c < 4; ++c) {
      const auto& p = syn.screen[faces[f].v[c]];
      x0 = std::min(x0, p[0]);
      x1 = std::max(x1, p[0]);
      y0 = std::min(y0, p[1]);
      y1 = std::max(y1, p[1]);
      front = front || p[2] < 0;
      back = back || p[2] > 0;
    }
    std::set<uint32_t> tiles;
    std::array<int, 4> r = {1 << 30, 1 << 30, -1, -1};
    const bool whole = cfg.perspective && front && back;
    h.straddling += whole;
    std::vector<std::array<double, 2>> in_box;
    for (int row = 0; row < cfg.height * q; ++row) {
      const double y = cfg.height - (row + 0.5) / q;
      if (!whole && (y < y0 || y > y1)) continue;
      for (int col = 0; col < cfg.width * q; ++col) {
        const double x = (col + 0.5) / q;
        if (!whole && (x < x0 || x > x1)) continue;
        const int tx = col / ts, ty = row / ts;
        tiles.insert(uint32_t(ty * tiles_x + tx));
        r = {std::min(r[0], tx), std::min(r[1], ty), std::max(r[2], tx), std::max(r[3], ty)};
        in_box.push_back({x, y});
        ++h.box_samples[f][uint32_t(ty * tiles_x + tx)];
      }
    }
    if (tiles.empty()) {
      ++h.culled;
      h.box_samples.erase(f);
      continue;
    }
    if (!whole && in_box.size() <= GL_EXACT_CULL_SAMPLES) {
      const auto& p0 = syn.screen[faces[f].v[0]];
      const auto& p1 = syn.screen[faces[f].v[1]];
      const auto& p2 = syn.screen[faces[f].v[2]];
      const auto& p3 = syn.screen[faces[f].v[3]];
      bool inside = false, outside = true;
      for (const auto& s : in_box) {
        const int a = host_inside(p0, p1, p2, s[0], s[1]), b = host_inside(p0, p2, p3, s[0], s[1]);
        inside = inside || a == 1 || b == 1;
        outside = outside && a == -1 && b == -1;
      }
      if (outside) {
        ++h.culled;
        ++h.culled_uncovered;
        h.box_samples.erase(f);
        continue;
      }
      if (!inside) h.either.insert(f);
    }
    ++h.in_image;
    h.references += tiles.size();
    h.rects[f] = r;
    for (uint32_t t : tiles) h.buckets[t].insert(f);
  }
  return h;
}

void check_view_sort(const SortConfig& cfg, unsigned seed) {
  ClQueue& q = test::queue();
  SCOPED_TRACE(std::string(cfg.perspective ? "perspective" : "orthographic") + " image " +
               std::to_string(cfg.width) + "x" + std::to_string(cfg.height) + ", tile " + std::to_string(cfg.tile) +
               ", q " + std::to_string(cfg.q) + ", seed " + std::to_string(seed));
  Synthetic syn = make_synthetic(cfg, seed);
  std::vector<std::unique_ptr<StructuredSource>> owned;
  std::vector<const FaceSource*> sources;
  for (size_t b = 0; b < syn.grid.blocks.size(); ++b) {
    owned.push_back(std::make_unique<StructuredSource>(syn.grid.blocks[b], "(synthetic)", b));
    sources.push_back(owned.back().get());
  }
  DeviceGrid dg = setup_grid(q, sources, {}, "(synthetic)");
  std::vector<GlFace> faces = dg.faces.download(q, "faces");
  HostSort want = host_sort(cfg, faces, syn);
  // The synthetic case must exercise every branch of the rule.
  ASSERT_GT(want.in_image, 0u);
  ASSERT_GT(want.culled, 0u);
  if (cfg.q == 1) {
    ASSERT_GT(want.culled_uncovered, 0u) << "some face must be culled for covering none of its box's samples";
  }
  ASSERT_GT(count_faces(faces.data(), faces.size()).none, 0u);
  ASSERT_GT(want.references, want.in_image) << "some face must span several tiles";
  if (cfg.perspective) {
    ASSERT_GT(want.straddling, 0u) << "some face must straddle the eye plane";
  }

  GlFrame fr{};
  fr.width = cfg.width;
  fr.height = cfg.height;
  fr.tile = cfg.tile;
  fr.tiles_x = (cfg.width + cfg.tile - 1) / cfg.tile;
  fr.tiles_y = (cfg.height + cfg.tile - 1) / cfg.tile;
  fr.spp_side = cfg.q;
  fr.perspective = cfg.perspective;
  fr.persp_w = syn.persp_w;
  fr.persp_h = syn.persp_h;
  fr.n_blocks = int(syn.grid.blocks.size());
  const size_t n_tiles = size_t(fr.tiles_x) * size_t(fr.tiles_y);

  DeviceBuffer<float> d_nodes(q, syn.nodes, "synthetic nodes");
  ViewSort sort(q, dg.face_slots, cfg.min_stripe_chunks);
  sort.set_geometry(cfg.perspective ? " -DGL_PERSPECTIVE" : "");
  // Rects start empty (x0 > x1): only the faces in the image get one, and
  // their rects below must be the kernel's.
  sort.rects().fill(q, cl_uint2{{1u, 0u}}, "rects");
  // The depth range the front-to-back order spans: the nodes' (with a
  // margin, as the renderer's bounding sphere gives).
  double zlo = 1e300, zhi = -1e300;
  for (size_t n = 0; n + 3 < syn.nodes.size(); n += 4) {
    const double d = cfg.perspective ? -double(syn.nodes[n + 2]) : double(syn.nodes[n + 2]);
    zlo = std::min(zlo, d), zhi = std::max(zhi, d);
  }
  const float depth_lo = float(zlo - 0.1 * (zhi - zlo)), depth_hi = float(zhi + 0.1 * (zhi - zlo));
  const ViewSortResult got = sort.run(dg.faces, d_nodes.buffer(), fr, dg.blocks, depth_lo, depth_hi);
  // Faces with a sample near an edge: the kernel's tolerance decides.
  {
    const std::vector<cl_uint2> k_rects = sort.rects().download(q, "rects");
    for (uint32_t f : want.either) {
      if (unpack(k_rects[f])[0] <= unpack(k_rects[f])[2]) continue;
      const auto& r = want.rects.at(f);
      for (int ty = r[1]; ty <= r[3]; ++ty)
        for (int tx = r[0]; tx <= r[2]; ++tx) want.buckets[size_t(ty) * size_t(fr.tiles_x) + size_t(tx)].erase(f);
      want.references -= uint64_t(r[2] - r[0] + 1) * uint64_t(r[3] - r[1] + 1);
      want.rects.erase(f);
      want.box_samples.erase(f);
      --want.in_image;
      ++want.culled;
    }
  }
  EXPECT_EQ(got.faces_in_image, want.in_image) << "faces in image";
  EXPECT_EQ(got.references, want.references) << "face references";
  std::vector<uint32_t> counts = sort.counts().download(q, "counts");
  ASSERT_EQ(counts.size(), n_tiles);
  for (size_t t = 0; t < n_tiles; ++t) EXPECT_EQ(counts[t], want.buckets[t].size()) << "tile " << t << " count";

  std::vector<cl_uint2> rects = sort.rects().download(q, "rects");
  for (uint32_t f = 0; f < faces.size(); ++f) {
    const std::array<int, 4> r = unpack(rects[f]);
    auto it = want.rects.find(f);
    // Only the faces in the image have one (the chunk masks say which).
    if (it != want.rects.end()) {
      EXPECT_EQ(r, it->second) << "face " << f << " tile rect";
    }
  }

  std::vector<uint32_t> offsets = sort.offsets().download(q, "offsets");
  std::vector<uint32_t> refs = sort.refs().download(q, "refs");
  uint32_t expect_offset = 0;
  for (size_t t = 0; t < n_tiles; ++t) {
    EXPECT_EQ(offsets[t], expect_offset) << "tile " << t << " offset";
    expect_offset += counts[t];
    if (offsets[t] + counts[t] > refs.size()) {
      ADD_FAILURE() << "tile " << t << " bucket runs past the reference buffer";
      continue;
    }
    std::vector<uint32_t> bucket(refs.begin() + offsets[t], refs.begin() + offsets[t] + counts[t]);
    std::sort(bucket.begin(), bucket.end());
    EXPECT_TRUE(std::adjacent_find(bucket.begin(), bucket.end()) == bucket.end()) << "tile " << t << " holds a face twice";
    EXPECT_EQ(std::set<uint32_t>(bucket.begin(), bucket.end()), want.buckets[t]) << "tile " << t << " bucket";
  }
  EXPECT_EQ(expect_offset, got.references) << "buckets add up to the references";

  // Per tile, the samples of its faces' boxes inside it (the lists' sizing).
  {
    std::vector<uint32_t> want_areas(n_tiles, 0);
    for (const auto& [f, per_tile] : want.box_samples)
      for (const auto& [t, n] : per_tile) want_areas[t] += n;
    EXPECT_EQ(sort.areas().download(q, "areas"), want_areas) << "tile box areas";
    const double ts = double(cfg.tile) * cfg.q;
    EXPECT_DOUBLE_EQ(got.max_box_density,
                     double(*std::max_element(want_areas.begin(), want_areas.end())) / (ts * ts));
  }

  // The faces in the image in front-to-back order (the fill's order): each
  // once, by nearest node depth up to one of the sort's bins.
  {
    std::vector<uint32_t> order = sort.order().download(q, "order");
    ASSERT_GE(order.size(), got.faces_in_image);
    order.resize(size_t(got.faces_in_image));
    std::set<uint32_t> seen(order.begin(), order.end()), want_faces;
    for (const auto& kv : want.rects) want_faces.insert(kv.first);
    EXPECT_EQ(seen.size(), order.size()) << "a face is in the order twice";
    EXPECT_EQ(seen, want_faces) << "the order holds exactly the faces in the image";
    auto near_depth = [&](uint32_t f) {
      double d = 1e300;
      for (int c = 0; c < 4; ++c) {
        const double z = syn.nodes[4 * size_t(faces[f].v[c]) + 2];
        d = std::min(d, cfg.perspective ? -z : z);
      }
      return d;
    };
    const double bin = (double(depth_hi) - double(depth_lo)) / ViewSort::kDepthBins * 1.001 + 1e-6 * std::max(1.0, std::fabs(zhi));
    size_t inversions = 0;
    for (size_t i = 1; i < order.size(); ++i)
      if (near_depth(order[i]) < near_depth(order[i - 1]) - bin) ++inversions;
    EXPECT_EQ(inversions, 0u) << "faces out of front-to-back order by more than a bin";
  }

  // view_sort_count's own statistics (faces in image, culled, references),
  // read straight from the kernel: the ViewSort driver reports only the
  // first and the last, so a culled count that goes wrong shows only here.
  {
    cl::Kernel count = q.runtime().kernel("view_sort", "view_sort_count", cfg.perspective ? " -DGL_PERSPECTIVE" : "");
    DeviceBuffer<cl_uint2> k_rects(q, faces.size(), "rects");
    DeviceBuffer<uint32_t> k_counts(q, n_tiles, "counts"), k_stats(q, 4, "stats");
    const ChunkPlan plan = plan_chunks(dg.blocks, cfg.min_stripe_chunks);
    if (cfg.min_stripe_chunks == 1) {
      EXPECT_GT(plan.stripes, 8u) << "the test means many stripes";
    }
    DeviceBuffer<uint16_t> k_bins(q, faces.size(), "depth bins");
    DeviceBuffer<uint32_t> k_bin_counts(q, size_t(ViewSort::kDepthBins) * plan.stripes, "depth bin counts");
    DeviceBuffer<uint32_t> k_areas(q, n_tiles, "tile box areas");
    DeviceBuffer<cl_uint4> k_ranges(q, plan.ranges, "face ranges");
    k_areas.fill(q, 0, "tile box areas");
    k_counts.fill(q, 0, "counts");
    k_stats.fill(q, 0, "stats");
    k_bin_counts.fill(q, 7, "depth bin counts");  // the kernel writes every count
    // Every range's chunks of GL_COUNT_CHUNK faces in one launch: a mask each.
    DeviceBuffer<uint32_t> k_masks(q, plan.chunks, "face chunk masks");
    set_args(count, "view_sort_count", dg.faces, k_ranges, cl_uint(plan.ranges.size()), plan.chunks,
             plan.stripe_chunks, d_nodes.buffer(), fr, k_rects, k_counts, k_stats, 0.0f, 0.0f, k_bins, k_bin_counts,
             k_areas, k_masks);
    run_1d(q, count, size_t(plan.stripes) * GL_COUNT_GROUP, GL_COUNT_GROUP, "view_sort_count");
    q.finish("view_sort_count");
    // A chunk's mask: bit c for its face c in the image (the order pass reads only those).
    const std::vector<uint32_t> masks = k_masks.download(q, "face chunk masks");
    size_t mask_mismatches = 0;
    for (size_t i = 0; i < dg.blocks.size(); ++i)
      for (uint32_t j = 0; j < dg.blocks[i].face_count; ++j) {
        const uint32_t f = dg.blocks[i].face_first + j;
        const bool bit = (masks[plan.ranges[i].s[2] + j / GL_COUNT_CHUNK] >> (j % GL_COUNT_CHUNK)) & 1u;
        mask_mismatches += bit != (want.rects.count(f) > 0);
      }
    EXPECT_EQ(mask_mismatches, 0u) << "view_sort_count: chunk masks of the faces in the image";
    const std::vector<uint32_t> st = k_stats.download(q, "stats");
    EXPECT_EQ(st[0], want.in_image) << "view_sort_count: faces in image";
    EXPECT_EQ(st[1], want.culled) << "view_sort_count: faces culled";
    EXPECT_EQ(st[2], want.references) << "view_sort_count: references";
    EXPECT_EQ(k_counts.download(q, "counts"), counts) << "view_sort_count: the driver's tile counts";
    // No depth range given: every face in the image is in bin 0, counted
    // per stripe (bin-major: bin b of stripe s at b * stripes + s).
    const std::vector<uint32_t> bc = k_bin_counts.download(q, "depth bin counts");
    uint64_t in_bin0 = 0, elsewhere = 0;
    for (size_t i = 0; i < bc.size(); ++i) (i < plan.stripes ? in_bin0 : elsewhere) += bc[i];
    EXPECT_EQ(in_bin0, want.in_image) << "view_sort_count: bin 0's counts over the stripes";
    EXPECT_EQ(elsewhere, 0u) << "view_sort_count: every other bin's counts";
  }

  // Blocks skipped by the renderer (outside the view) are skipped by the
  // sort: only the ranges given are counted.
  std::vector<BlockRange> first_two(dg.blocks.begin(), dg.blocks.begin() + 2);
  const ViewSortResult part = sort.run(dg.faces, d_nodes.buffer(), fr, first_two);
  uint64_t want_part = 0;
  for (auto& [f, r] : want.rects) want_part += f < dg.blocks[2].face_first;
  EXPECT_EQ(part.faces_in_image, want_part);
}

}  // namespace

TEST(ViewSortKernel, OrthographicOneSamplePerPixelMatchesBruteForce) { check_view_sort({37, 29, 8, 1}, 11); }
TEST(ViewSortKernel, OrthographicFourSamplesPerPixelMatchesBruteForce) { check_view_sort({37, 29, 8, 2}, 12); }
TEST(ViewSortKernel, OrthographicNineSamplesLargeTilesMatchesBruteForce) { check_view_sort({45, 33, 16, 3}, 13); }
TEST(ViewSortKernel, OrthographicOneChunkPerStripeMatchesBruteForce) { check_view_sort({37, 29, 8, 2, false, 1}, 14); }
// More tiles than the count pass keeps in local memory (GL_LOCAL_TILES):
// the tile counts and areas go to global memory directly.
TEST(ViewSortKernel, OrthographicMoreTilesThanLocalCountsMatchesBruteForce) {
  static_assert(70 * 60 > GL_LOCAL_TILES, "the image must have more tiles than the local counts hold");
  check_view_sort({70, 60, 1, 1}, 15);
}
TEST(ViewSortKernel, PerspectiveOneSamplePerPixelMatchesBruteForce) { check_view_sort({37, 29, 8, 1, true}, 21); }
TEST(ViewSortKernel, PerspectiveOneChunkPerStripeMatchesBruteForce) { check_view_sort({41, 23, 16, 2, true, 1}, 23); }

// The count and order passes' division of the work: chunks numbered across
// the ranges (an empty range holds none), stripes that cover them all.
TEST(ViewSortPlan, ChunksNumberedAcrossRangesAndStripesCoverThem) {
  std::vector<BlockRange> blocks(4);
  blocks[0].face_first = 0, blocks[0].face_count = 70;   // 3 chunks
  blocks[1].face_first = 70, blocks[1].face_count = 0;   // none
  blocks[2].face_first = 90, blocks[2].face_count = 32;  // 1
  blocks[3].face_first = 200, blocks[3].face_count = 33; // 2
  const ChunkPlan p = plan_chunks(blocks, 2);
  ASSERT_EQ(p.ranges.size(), 4u);
  const uint32_t first_chunk[4] = {0, 3, 3, 4};
  for (int r = 0; r < 4; ++r) {
    EXPECT_EQ(p.ranges[size_t(r)].s[0], blocks[size_t(r)].face_first);
    EXPECT_EQ(p.ranges[size_t(r)].s[1], blocks[size_t(r)].face_count);
    EXPECT_EQ(p.ranges[size_t(r)].s[2], first_chunk[r]) << "range " << r;
  }
  EXPECT_EQ(p.chunks, 6u);
  EXPECT_EQ(p.stripe_chunks, 2u);
  EXPECT_EQ(p.stripes, 3u);
  // Never more than kMaxStripes, always every chunk.
  std::vector<BlockRange> big(1);
  big[0].face_count = 4000000;
  const ChunkPlan q = plan_chunks(big, 1);
  EXPECT_EQ(q.stripes, ViewSort::kMaxStripes);
  EXPECT_GE(uint64_t(q.stripes) * q.stripe_chunks, q.chunks);
  EXPECT_LT(uint64_t(q.stripes - 1) * q.stripe_chunks, q.chunks);
  const ChunkPlan none = plan_chunks({}, 256);
  EXPECT_EQ(none.chunks, 0u);
  EXPECT_EQ(none.stripes, 1u);
}
TEST(ViewSortKernel, PerspectiveFourSamplesPerPixelMatchesBruteForce) { check_view_sort({41, 23, 16, 2, true}, 22); }
