#include "reference/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "reference/unstructured_reference.h"

namespace gridlight::reference {
namespace {

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 unit(V3 a) { return (1.0 / std::sqrt(dot(a, a))) * a; }

struct RefFace {
  uint32_t n[4];  // global node ids, cyclic
  int block;
  int kind;       // 1 internal, 2 external, 3 wall
  int wall;       // index into scene.walls, or -1
  double color[3] = {0, 0, 0};  // a geometry triangle's colour (kind 4)
  uint64_t index; // SPEC 6 face index
};

struct Hit {
  double t, s;
  int block, kind, wall;
  const double* color;
  uint64_t face;
  int tri;
  V3 normal;
};

// Faces of structured block b in SPEC 6 order, with kinds from live cells
// (SPEC 2) and walls from the scene (SPEC 3); node ids from node_base, face
// indices from *face_index on.
void structured_faces(const Scene& scene, const StructuredBlock& B, size_t b, uint32_t node_base,
                      uint64_t* face_index_io, std::vector<RefFace>& faces) {
  uint64_t& face_index = *face_index_io;
  {
    const int ni = B.ni, nj = B.nj, nk = B.nk;
    auto node = [&](int i, int j, int k) { return uint32_t(i + ni * (j + nj * k)); };
    auto cell_live = [&](int i, int j, int k) {
      if (i < 0 || j < 0 || k < 0 || i >= ni - 1 || j >= nj - 1 || k >= nk - 1) return false;
      for (int c = 0; c < 8; ++c)
        if (!B.live(node(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2)))) return false;
      return true;
    };
    for (int family = 0; family < 3; ++family) {
      const int ei = family == 0 ? ni : ni - 1, ej = family == 1 ? nj : nj - 1, ek = family == 2 ? nk : nk - 1;
      for (int k = 0; k < ek; ++k)
        for (int j = 0; j < ej; ++j)
          for (int i = 0; i < ei; ++i, ++face_index) {
            int a[3] = {i, j, k};
            int lo[3] = {i, j, k};
            lo[family] -= 1;
            const int live = int(cell_live(lo[0], lo[1], lo[2])) + int(cell_live(a[0], a[1], a[2]));
            if (live == 0) continue;
            // In-plane axes p < q.
            const int p = family == 0 ? 1 : 0, q = family == 2 ? 1 : 2;
            int c1[3] = {i, j, k}, c2[3] = {i, j, k}, c3[3] = {i, j, k};
            c1[p] += 1;
            c2[p] += 1;
            c2[q] += 1;
            c3[q] += 1;
            RefFace f;
            f.n[0] = node_base + node(i, j, k);
            f.n[1] = node_base + node(c1[0], c1[1], c1[2]);
            f.n[2] = node_base + node(c2[0], c2[1], c2[2]);
            f.n[3] = node_base + node(c3[0], c3[1], c3[2]);
            f.block = int(b);
            f.kind = live == 2 ? 1 : 2;
            f.wall = -1;
            f.index = face_index;
            if (f.kind == 2) {
              for (size_t w = 0; w < scene.walls.size() && f.wall < 0; ++w) {
                const WallSpec& ws = scene.walls[w];
                if (ws.block != int(b)) continue;
                const int axis = ws.surface[0] - 'i';
                const bool mx = ws.surface[1] == 'm' && ws.surface[2] == 'a';
                if (axis != family) continue;
                const int plane = axis == 0 ? i : axis == 1 ? j : k;
                const int want = mx ? (axis == 0 ? ni : axis == 1 ? nj : nk) - 1 : 0;
                if (plane != want) continue;
                bool inside = true;
                const int* corners[4] = {a, c1, c2, c3};
                for (const int* c : corners) {
                  if (ws.has_i && (c[0] < ws.i[0] || c[0] > ws.i[1])) inside = false;
                  if (ws.has_j && (c[1] < ws.j[0] || c[1] > ws.j[1])) inside = false;
                  if (ws.has_k && (c[2] < ws.k[0] || c[2] > ws.k[1])) inside = false;
                }
                if (inside) {
                  f.kind = 3;
                  f.wall = int(w);
                }
              }
            }
            faces.push_back(f);
          }
    }
  }
}

// What the renderer below needs of any mix of blocks: nodes in global
// order with scalar and live flag, and every face.
struct RefMesh {
  std::vector<V3> pos;
  std::vector<double> sval;
  std::vector<char> live;
  std::vector<RefFace> faces;
  size_t nblocks = 0;
};

Image render_mesh(const Scene& scene, const RefMesh& mesh, ReferenceStats* stats);

double tf_value(const std::vector<double>& us, const std::vector<double>& vs, double u) {
  // Piecewise linear, constant beyond the ends; at a step the later point wins.
  if (u < us.front()) return vs.front();
  size_t i = 0;
  for (size_t k = 0; k < us.size(); ++k)
    if (us[k] <= u) i = k;
  if (i + 1 == us.size()) return vs[i];
  return vs[i] + (u - us[i]) / (us[i + 1] - us[i]) * (vs[i + 1] - vs[i]);
}

}  // namespace

Image render_reference(const Scene& scene, const StructuredGrid& grid, const std::vector<std::vector<double>>& scalar,
                       ReferenceStats* stats) {
  RefMesh mesh;
  uint64_t face_index = 0;
  for (size_t b = 0; b < grid.blocks.size(); ++b) {
    const StructuredBlock& B = grid.blocks[b];
    structured_faces(scene, B, b, uint32_t(mesh.pos.size()), &face_index, mesh.faces);
    for (int64_t n = 0; n < B.node_count(); ++n) {
      mesh.pos.push_back({B.x[size_t(n)], B.y[size_t(n)], B.z[size_t(n)]});
      mesh.sval.push_back(scalar[b][size_t(n)]);
      mesh.live.push_back(B.live(n));
    }
  }
  mesh.nblocks = grid.blocks.size();
  return render_mesh(scene, mesh, stats);
}

Image render_reference(const Scene& scene, const SceneData& data, ReferenceStats* stats) {
  RefMesh mesh;
  uint64_t face_index = 0;
  for (size_t b = 0; b < data.blocks.size(); ++b) {
    const uint32_t base = uint32_t(mesh.pos.size());
    const std::vector<double>& s = data.blocks[b].scalar;
    if (const StructuredBlock* B = std::get_if<StructuredBlock>(&data.blocks[b].geometry)) {
      structured_faces(scene, *B, b, base, &face_index, mesh.faces);
      for (int64_t n = 0; n < B->node_count(); ++n) {
        mesh.pos.push_back({B->x[size_t(n)], B->y[size_t(n)], B->z[size_t(n)]});
        mesh.live.push_back(B->live(n));
      }
    } else {
      const UnstructuredBlock& U = std::get<UnstructuredBlock>(data.blocks[b].geometry);
      std::vector<char> used;
      for (const ReferenceFace& uf : unstructured_faces(U, &used)) {
        RefFace f;
        for (int k = 0; k < 4; ++k) f.n[k] = base + uf.nodes[size_t(k)];
        f.block = int(b);
        f.kind = uf.cells == 2 ? 1 : 2;
        f.wall = -1;
        f.index = face_index++;
        mesh.faces.push_back(f);
      }
      for (size_t n = 0; n < U.x.size(); ++n) {
        mesh.pos.push_back({U.x[n], U.y[n], U.z[n]});
        mesh.live.push_back(used[n]);
      }
    }
    mesh.sval.insert(mesh.sval.end(), s.begin(), s.end());
  }
  // Embedded geometry (SPEC 3): nodes after all data nodes, faces after all
  // data faces; a polygon was split on reading; no node of it is live.
  for (size_t g = 0; g < data.geometry.size(); ++g) {
    const SurfaceMesh& m = data.geometry[g];
    const uint32_t base = uint32_t(mesh.pos.size());
    for (size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
      RefFace f;
      f.n[0] = base + m.triangles[t];
      f.n[1] = base + m.triangles[t + 1];
      f.n[2] = f.n[3] = base + m.triangles[t + 2];
      f.block = -1;
      f.kind = 4;
      f.wall = -1;
      for (int c = 0; c < 3; ++c) f.color[c] = m.color[size_t(c)];
      f.index = face_index++;
      mesh.faces.push_back(f);
    }
    for (size_t n = 0; n < m.x.size(); ++n) {
      mesh.pos.push_back({m.x[n], m.y[n], m.z[n]});
      mesh.sval.push_back(0);
      mesh.live.push_back(0);
    }
  }
  mesh.nblocks = data.blocks.size();
  return render_mesh(scene, mesh, stats);
}

namespace {

Image render_mesh(const Scene& scene, const RefMesh& mesh, ReferenceStats* stats) {
  // Live bounds and the scalar's range over live nodes.
  const std::vector<V3>& pos = mesh.pos;
  const std::vector<double>& sval = mesh.sval;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  double smin = 1e300, smax = -1e300;
  for (size_t n = 0; n < pos.size(); ++n) {
    if (!mesh.live[n]) continue;
    const double c[3] = {pos[n].x, pos[n].y, pos[n].z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], c[a]);
      hi[a] = std::max(hi[a], c[a]);
    }
    if (std::isfinite(sval[n])) {
      smin = std::min(smin, sval[n]);
      smax = std::max(smax, sval[n]);
    }
  }
  const V3 centre{(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
  const V3 extent{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  const double diag = std::sqrt(dot(extent, extent));

  // Camera (SPEC 3 automatic camera, SPEC 4 basis).
  const CameraSpec& cs = scene.camera;
  V3 eye, focal;
  if (!cs.has_position && !cs.has_focal_point) {
    focal = centre;
    eye = centre + V3{0, 0, 2 * diag};
  } else {
    eye = {cs.position[0], cs.position[1], cs.position[2]};
    focal = {cs.focal_point[0], cs.focal_point[1], cs.focal_point[2]};
  }
  const double scale = cs.parallel_scale_auto ? 1.05 * 0.5 * std::max(extent.x, extent.y) : cs.parallel_scale;
  const V3 w = unit(eye - focal);
  const V3 u = unit(cross({cs.view_up[0], cs.view_up[1], cs.view_up[2]}, w));
  const V3 v = cross(w, u);
  const int W = scene.image.width, H = scene.image.height;
  const int q = int(std::lround(std::sqrt(double(scene.image.samples_per_pixel))));
  const double h = 2 * scale, width = h * W / H;
  const double hp = 2 * std::tan(cs.view_angle * M_PI / 360), wp = hp * W / H;

  // Transfer function.
  const auto& tf = scene.transfer_function;
  const double r0 = tf.range_auto ? smin : tf.range[0], r1 = tf.range_auto ? smax : tf.range[1];
  const double ud = tf.unit_distance_auto ? diag / 100 : tf.unit_distance;
  std::vector<double> cu, cr, cg, cb, ou, oa;
  for (auto& p : tf.color) {
    cu.push_back(p[0]);
    cr.push_back(p[1]);
    cg.push_back(p[2]);
    cb.push_back(p[3]);
  }
  for (auto& p : tf.opacity) {
    ou.push_back(p[0]);
    oa.push_back(p[1]);
  }
  auto u_of = [&](double s) { return r1 > r0 ? (s - r0) / (r1 - r0) : 0.0; };
  const bool exact = scene.render.optical_model == "exact";
  const bool preint = scene.render.optical_model == "preintegrated";
  std::vector<double> breaks = cu;
  breaks.push_back(0.0);
  breaks.push_back(1.0);
  breaks.insert(breaks.end(), ou.begin(), ou.end());
  for (size_t i = 0; i + 1 < ou.size(); ++i) {
    const double cap = 1 - 1e-6;
    if ((oa[i] < cap) != (oa[i + 1] < cap) && ou[i + 1] > ou[i])
      breaks.push_back(ou[i] + (cap - oa[i]) / (oa[i + 1] - oa[i]) * (ou[i + 1] - ou[i]));
  }
  // Where a segment from scalar s0 to s1 crosses a breakpoint, as fractions
  // of the segment, with 0 and 1: the pieces on which a and c are linear.
  auto cuts_of = [&](double s0, double s1) {
    const double ua = u_of(s0), ub = u_of(s1);
    std::vector<double> cuts = {0.0, 1.0};
    for (double b : breaks)
      if (ub != ua) {
        const double f = (b - ua) / (ub - ua);
        if (f > 0 && f < 1) cuts.push_back(f);
      }
    std::sort(cuts.begin(), cuts.end());
    return cuts;
  };
  auto lookup = [&](double s, double* rho, double c[3]) {
    if (!std::isfinite(s)) {  // gridlight's reading: non-finite scalars are transparent
      *rho = 0;
      c[0] = c[1] = c[2] = 0;
      return;
    }
    const double uu = std::clamp(u_of(s), 0.0, 1.0);
    const double a = tf_value(ou, oa, uu);
    *rho = -std::log(1 - std::min(a, 1 - 1e-6)) / ud;
    c[0] = tf_value(cu, cr, uu);
    c[1] = tf_value(cu, cg, uu);
    c[2] = tf_value(cu, cb, uu);
  };

  const std::vector<RefFace>& faces = mesh.faces;
  const int SW = W * q, SH = H * q;
  std::vector<std::vector<Hit>> hits(size_t(SW) * SH);

  // Sample ray of sample (sx, sy): sx = i*q + m, sy = j*q + n.
  auto sample_xy = [&](int sx, int sy, double* x, double* y) {
    *x = (sx + 0.5) / q / W - 0.5;
    *y = 0.5 - (sy + 0.5) / q / H;
  };
  auto ray = [&](int sx, int sy, V3* o, V3* d) {
    double x, y;
    sample_xy(sx, sy, &x, &y);
    if (cs.perspective) {
      *o = eye;
      *d = unit((-1.0) * w + (x * wp) * u + (y * hp) * v);
    } else {
      *o = eye + (x * width) * u + (y * h) * v;
      *d = (-1.0) * w;
    }
  };

  for (const RefFace& f : faces) {
    for (int tri = 0; tri < 2; ++tri) {
      uint32_t id[3] = {f.n[0], f.n[tri == 0 ? 1 : 2], f.n[tri == 0 ? 2 : 3]};
      std::sort(id, id + 3);  // vertices in ascending global index
      const V3 P[3] = {pos[id[0]], pos[id[1]], pos[id[2]]};
      // Image-plane coordinates (x right, y up) in units of the plane.
      double X[3], Y[3], Zc[3];
      V3 Cc[3];
      for (int c = 0; c < 3; ++c) {
        const V3 r = P[c] - eye;
        Cc[c] = {dot(r, u), dot(r, v), dot(r, w)};
        X[c] = Cc[c].x;
        Y[c] = Cc[c].y;
        Zc[c] = Cc[c].z;
      }
      // Samples to test: the projected box (with a margin) or, when a
      // perspective triangle straddles the eye plane, every sample.
      int sx0 = 0, sx1 = SW - 1, sy0 = 0, sy1 = SH - 1;
      bool all = false;
      double px[3], py[3];
      for (int c = 0; c < 3; ++c) {
        if (cs.perspective) {
          if (Zc[c] == 0) all = true;
          px[c] = (X[c] / -Zc[c] / wp + 0.5) * SW;
          py[c] = (0.5 - Y[c] / -Zc[c] / hp) * SH;
        } else {
          px[c] = (X[c] / width + 0.5) * SW;
          py[c] = (0.5 - Y[c] / h) * SH;
        }
      }
      if (cs.perspective && !((Zc[0] < 0 && Zc[1] < 0 && Zc[2] < 0) || (Zc[0] > 0 && Zc[1] > 0 && Zc[2] > 0)))
        all = true;
      if (!all) {
        sx0 = std::max(0, int(std::floor(std::min({px[0], px[1], px[2]}))) - 2);
        sx1 = std::min(SW - 1, int(std::ceil(std::max({px[0], px[1], px[2]}))) + 2);
        sy0 = std::max(0, int(std::floor(std::min({py[0], py[1], py[2]}))) - 2);
        sy1 = std::min(SH - 1, int(std::ceil(std::max({py[0], py[1], py[2]}))) + 2);
      }
      const V3 n3 = cross(P[1] - P[0], P[2] - P[0]);
      for (int sy = sy0; sy <= sy1; ++sy)
        for (int sx = sx0; sx <= sx1; ++sx) {
          double x, y;
          sample_xy(sx, sy, &x, &y);
          // Edge values in canonical order (lower index first).
          const int ea[3] = {0, 1, 0}, eb[3] = {1, 2, 2};
          double e[3];
          double gdx[3], gdy[3];  // direction of each canonical edge in the image
          for (int k = 0; k < 3; ++k) {
            const int a = ea[k], b = eb[k];
            if (cs.perspective) {
              const V3 d{x * wp, y * hp, -1};
              e[k] = dot(cross(Cc[a], Cc[b]), d);
              // gradient of e wrt (x, y) is (n.x wp, n.y hp) = (-dy, dx) of the edge direction
              const V3 nn = cross(Cc[a], Cc[b]);
              gdx[k] = nn.y * hp;
              gdy[k] = -nn.x * wp;
            } else {
              const double sxp = x * width, syp = y * h;
              e[k] = (X[b] - X[a]) * (syp - Y[a]) - (Y[b] - Y[a]) * (sxp - X[a]);
              gdx[k] = X[b] - X[a];
              gdy[k] = Y[b] - Y[a];
            }
          }
          // Counter-clockwise run a->b->c->a: edge (a, c) runs backwards.
          double det;
          if (cs.perspective) det = dot(cross(Cc[0], Cc[1]), Cc[2]);
          else det = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
          if (det == 0) continue;  // edge-on
          const double sg = det > 0 ? 1 : -1;
          const double run[3] = {sg, sg, -sg};
          auto covered = [&](double side) {
            for (int k = 0; k < 3; ++k) {
              const double val = side * run[k] * e[k];
              const double dx = side * run[k] * gdx[k], dy = side * run[k] * gdy[k];
              if (val > 0) continue;
              if (val == 0 && (dy < 0 || (dy == 0 && dx < 0))) continue;
              return false;
            }
            return true;
          };
          const bool front = covered(1);
          const bool back = cs.perspective && covered(-1);
          if (!front && !back) continue;
          V3 o, d;
          ray(sx, sy, &o, &d);
          const double denom = dot(n3, d);
          if (denom == 0) continue;
          const double t = dot(n3, P[0] - o) / denom;
          const V3 X3 = o + t * d;
          // Barycentric coordinates on the 3D triangle.
          const double A = dot(n3, n3);
          const double b0 = dot(cross(P[1] - X3, P[2] - X3), n3) / A;
          const double b1 = dot(cross(P[2] - X3, P[0] - X3), n3) / A;
          const double b2 = 1 - b0 - b1;
          Hit hit;
          hit.t = t;
          hit.s = b0 * sval[id[0]] + b1 * sval[id[1]] + b2 * sval[id[2]];
          hit.block = f.block;
          hit.kind = f.kind;
          hit.wall = f.wall;
          hit.color = f.color;
          hit.face = f.index;
          hit.tri = tri;
          hit.normal = unit(n3);
          hits[size_t(sy) * SW + sx].push_back(hit);
        }
    }
  }

  Image img;
  img.width = W;
  img.height = H;
  img.rgba.assign(size_t(W) * H * 4, 0.0f);
  img.z.assign(size_t(W) * H, std::numeric_limits<float>::infinity());
  img.n.assign(size_t(W) * H, 0.0f);
  const size_t nblocks = mesh.nblocks;
  for (int sy = 0; sy < SH; ++sy)
    for (int sx = 0; sx < SW; ++sx) {
      std::vector<Hit>& hs = hits[size_t(sy) * SW + sx];
      std::sort(hs.begin(), hs.end(), [](const Hit& a, const Hit& b) {
        if (a.t != b.t) return a.t < b.t;
        if ((a.kind >= 3) != (b.kind >= 3)) return a.kind >= 3;  // walls and geometry first
        if (a.face != b.face) return a.face < b.face;
        return a.tri < b.tri;
      });
      V3 o, d;
      ray(sx, sy, &o, &d);
      std::vector<int> parity(nblocks, 0);
      int odd = 0;
      double T = 1, C[3] = {0, 0, 0}, z = std::numeric_limits<double>::infinity();
      bool stopped = false;
      int ncross = 0;
      int external = 0;
      for (size_t k = 0; k < hs.size(); ++k) {
        const Hit& cur = hs[k];
        if (!stopped && k > 0 && odd > 0 && cur.t > 0) {
          const Hit& prev = hs[k - 1];
          double t0 = prev.t, s0 = prev.s;
          if (t0 < 0) {
            s0 = prev.s + (cur.s - prev.s) * (0 - prev.t) / (cur.t - prev.t);
            t0 = 0;
          }
          const double len = cur.t - t0;
          if (len > 0 && exact && std::isfinite(s0) && std::isfinite(cur.s)) {
            // Integrate tau' = rho, C' = c rho exp(-tau) by RK4, with pieces
            // split where u crosses a transfer-function point, 0, 1 or the cap.
            const std::vector<double> cuts = cuts_of(s0, cur.s);
            double tau = 0, col[3] = {0, 0, 0};
            for (size_t pc = 0; pc + 1 < cuts.size(); ++pc) {
              const double f0 = cuts[pc], f1 = cuts[pc + 1];
              // Enough RK4 steps that rho * h stays below 1/40 on the piece.
              double rho_max = 0, cdummy[3];
              for (int e = 0; e <= 8; ++e) {
                double r;
                lookup(s0 + (cur.s - s0) * (f0 + (f1 - f0) * (e + 0.5) / 9.5), &r, cdummy);
                rho_max = std::max(rho_max, r);
              }
              const int steps = int(std::clamp(std::ceil(rho_max * (f1 - f0) * len * 40), 200.0, 200000.0));
              const double hstep = (f1 - f0) / steps * len;
              auto deriv = [&](double f, double tau_now, double out[4]) {
                double rho, c[3];
                lookup(s0 + (cur.s - s0) * f, &rho, c);
                out[0] = rho;
                for (int ch = 0; ch < 3; ++ch) out[1 + ch] = c[ch] * rho * std::exp(-tau_now);
              };
              // Evaluate strictly inside the piece at its ends (the value after a step holds).
              const double eps = (f1 - f0) * 1e-12;
              for (int st = 0; st < steps; ++st) {
                const double fa = std::max(f0 + eps, f0 + (f1 - f0) * st / steps);
                const double fb = std::min(f1 - eps, f0 + (f1 - f0) * (st + 1) / steps);
                const double fm = 0.5 * (fa + fb);
                double k1[4], k2[4], k3[4], k4[4];
                deriv(fa, tau, k1);
                deriv(fm, tau + hstep / 2 * k1[0], k2);
                deriv(fm, tau + hstep / 2 * k2[0], k3);
                deriv(fb, tau + hstep * k3[0], k4);
                for (int ch = 0; ch < 3; ++ch)
                  col[ch] += hstep / 6 * (k1[1 + ch] + 2 * k2[1 + ch] + 2 * k3[1 + ch] + k4[1 + ch]);
                tau += hstep / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
              }
            }
            for (int ch = 0; ch < 3; ++ch) C[ch] += T * col[ch];
            T *= std::exp(-tau);
            z = std::min(z, t0);
            if (1 - T >= scene.render.termination) stopped = true;
          } else if (len > 0 && preint && std::isfinite(s0) && std::isfinite(cur.s)) {
            // docs/SPEC_NOTES.md: tau and the opacity-weighted mean colour
            // integrated (8-point Gauss-Legendre on each piece between
            // transfer-function breakpoints), then the second-order colour.
            const std::vector<double> cuts = cuts_of(s0, cur.s);
            static const double gx[8] = {0.01985507175123188, 0.10166676129318664, 0.2372337950418355,
                                         0.4082826787521751,  0.5917173212478249,  0.7627662049581645,
                                         0.8983332387068134,  0.9801449282487681};
            static const double gw[8] = {0.05061426814518813, 0.11119051722668724, 0.15685332293894363,
                                         0.18134189168918100, 0.18134189168918100, 0.15685332293894363,
                                         0.11119051722668724, 0.05061426814518813};
            double irho = 0, ik[3] = {0, 0, 0};
            for (size_t pc = 0; pc + 1 < cuts.size(); ++pc)
              for (int g = 0; g < 8; ++g) {
                const double f = cuts[pc] + (cuts[pc + 1] - cuts[pc]) * gx[g], w = (cuts[pc + 1] - cuts[pc]) * gw[g];
                double rho, c[3];
                lookup(s0 + (cur.s - s0) * f, &rho, c);
                irho += w * rho;
                for (int ch = 0; ch < 3; ++ch) ik[ch] += w * c[ch] * rho;
              }
            double r0, r1, c0[3], c1[3];
            lookup(s0, &r0, c0);
            lookup(cur.s, &r1, c1);
            const double tau = len * irho, T1 = std::exp(-tau), alpha = 1 - T1;
            const double fo = tau < 1e-3 ? tau / 2 - tau * tau / 3 : alpha / tau - T1;
            for (int ch = 0; ch < 3; ++ch) {
              const double cbar = irho > 0 ? std::clamp(ik[ch] / irho, 0.0, 1.0) : (c0[ch] + c1[ch]) / 2;
              const double dc = c1[ch] - c0[ch];
              C[ch] += T * ((cbar - dc / 2) * alpha + dc * fo);
            }
            T *= T1;
            z = std::min(z, t0);
            if (1 - T >= scene.render.termination) stopped = true;
          } else if (len > 0 && (exact || preint)) {
            z = std::min(z, t0);  // a transparent (non-finite) segment
          } else if (len > 0) {
            double rho0, rho1, c0[3], c1[3];
            lookup(s0, &rho0, c0);
            lookup(cur.s, &rho1, c1);
            const double alpha = 1 - std::exp(-(rho0 + rho1) / 2 * len);
            for (int ch = 0; ch < 3; ++ch) C[ch] += T * (c0[ch] + c1[ch]) / 2 * alpha;
            T *= 1 - alpha;
            z = std::min(z, t0);
            if (1 - T >= scene.render.termination) stopped = true;
          }
        }
        if (!stopped && cur.kind >= 3 && cur.t > 0) {
          const double shade = 0.2 + 0.8 * std::fabs(dot(cur.normal, d));
          for (int ch = 0; ch < 3; ++ch)
            C[ch] += T * (cur.kind == 3 ? scene.walls[size_t(cur.wall)].color[size_t(ch)] : cur.color[ch]) * shade;
          T = 0;
          z = std::min(z, cur.t);
          stopped = true;
        }
        if (cur.kind == 2 || cur.kind == 3) {  // external faces and walls; geometry counts toward no parity
          parity[size_t(cur.block)] ^= 1;
          odd += parity[size_t(cur.block)] ? 1 : -1;
          ++external;
        }
        if (cur.t > 0 && cur.kind != 4) ++ncross;  // N counts the data's faces
      }
      if (stats) {
        stats->crossings += hs.size();
        if (external % 2) stats->odd_samples++;
      }
      const size_t pix = size_t(sy / q) * W + size_t(sx / q);
      const double inv = 1.0 / (q * q);
      for (int ch = 0; ch < 3; ++ch) img.rgba[4 * pix + size_t(ch)] += float(C[ch] * inv);
      img.rgba[4 * pix + 3] += float((1 - T) * inv);
      img.z[pix] = std::min(img.z[pix], float(z));
      img.n[pix] += float(ncross * inv);
    }
  return img;
}

}  // namespace

}  // namespace gridlight::reference
