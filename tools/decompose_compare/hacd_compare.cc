// HACD (Debian libbullet-extras-dev) on a closed non-convex OBJ: how many pieces, and whether
// their union contains the solid (random points inside the solid that no piece holds) and how
// much it adds (points in a piece outside the solid). A measurement for docs/geometry.md, not
// part of the build:
//   g++ -O2 -std=c++17 -I/usr/include/bullet tools/decompose_compare/hacd_compare.cc -lHACD -o
//   /tmp/hacd_compare /tmp/hacd_compare assets/gate_fused.obj [clusters] [concavity]
#include <HACD/hacdHACD.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "common.h"

int main(int argc, char** argv) {
  const Obj o = read_obj(argv[1]);
  const int clusters = argc > 2 ? std::atoi(argv[2]) : 2;
  const double concavity = argc > 3 ? std::atof(argv[3]) : 100.0;
  std::vector<HACD::Vec3<HACD::Real>> pts;
  for (const auto& p : o.v) pts.emplace_back(p[0], p[1], p[2]);
  std::vector<HACD::Vec3<long>> tris;
  for (const auto& t : o.f) tris.emplace_back(t[0], t[1], t[2]);
  HACD::HACD h;
  h.SetPoints(pts.data());
  h.SetNPoints(pts.size());
  h.SetTriangles(tris.data());
  h.SetNTriangles(tris.size());
  h.SetCompacityWeight(0.1);
  h.SetVolumeWeight(0.0);
  h.SetNClusters(clusters);
  h.SetNVerticesPerCH(100);
  h.SetConcavity(concavity);
  h.SetAddExtraDistPoints(false);
  h.SetAddNeighboursDistPoints(false);
  h.SetAddFacesPoints(false);
  const auto t0 = std::chrono::steady_clock::now();
  h.Compute();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::size_t n = h.GetNClusters();
  // each cluster's hull as triangles (outward): a point is in it iff it is on the inner side of all
  std::vector<std::vector<P3>> hv(n);
  std::vector<std::vector<std::array<int, 3>>> hf(n);
  for (std::size_t c = 0; c < n; ++c) {
    std::vector<HACD::Vec3<HACD::Real>> p(h.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> t(h.GetNTrianglesCH(c));
    h.GetCH(c, p.data(), t.data());
    for (auto& q : p) hv[c].push_back({q.X(), q.Y(), q.Z()});
    for (auto& q : t) hf[c].push_back({int(q.X()), int(q.Y()), int(q.Z())});
  }
  std::vector<P3> V;
  for (const auto& p : o.v) V.push_back(p);
  P3 lo = V[0], hi = V[0];
  for (const auto& p : V)
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  int in_solid = 0, missed = 0, extra = 0, outside = 0;
  for (int i = 0; i < 20000; ++i) {
    P3 p;
    for (int k = 0; k < 3; ++k) p[k] = lo[k] + u(rng) * (hi[k] - lo[k]);
    const bool s_in = inside(V, o.f, p);
    bool h_in = false;
    for (std::size_t c = 0; c < n && !h_in; ++c) h_in = inside(hv[c], hf[c], p);
    if (s_in) {
      ++in_solid;
      missed += !h_in;
    } else {
      ++outside;
      extra += h_in;
    }
  }
  std::printf(
      "HACD: %zu triangles, %zu pieces in %.3f s; of %d points inside the solid %d (%.2f %%) "
      "are in no piece; of %d outside, %d (%.2f %%) are in a piece\n",
      o.f.size(), n, s, in_solid, missed, 100.0 * missed / std::max(1, in_solid), outside, extra,
      100.0 * extra / std::max(1, outside));
}
