// Shared by the two comparison programs: an OBJ of triangles and point-in-solid by ray parity.
#pragma once
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

struct Obj {
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<int, 3>> f;
};

inline Obj read_obj(const std::string& path) {
  Obj o;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string k;
    s >> k;
    if (k == "v") {
      std::array<double, 3> p{};
      s >> p[0] >> p[1] >> p[2];
      o.v.push_back(p);
    } else if (k == "f") {
      std::array<int, 3> t{};
      s >> t[0] >> t[1] >> t[2];
      for (int& i : t) --i;
      o.f.push_back(t);
    }
  }
  return o;
}

using P3 = std::array<double, 3>;
inline P3 sub(P3 a, P3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline P3 crs(P3 a, P3 b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(P3 a, P3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// parity of crossings of a fixed generic ray (Möller–Trumbore)
inline bool inside(const std::vector<P3>& V, const std::vector<std::array<int, 3>>& F, P3 o) {
  const P3 d{0.5773502691896258, 0.5345224838248488, 0.6172133998483676};
  int hits = 0;
  for (const auto& t : F) {
    const P3 e1 = sub(V[t[1]], V[t[0]]), e2 = sub(V[t[2]], V[t[0]]), p = crs(d, e2);
    const double det = dot(e1, p);
    if (std::abs(det) < 1e-300) continue;
    const P3 s = sub(o, V[t[0]]);
    const double u = dot(s, p) / det;
    if (u < 0 || u > 1) continue;
    const P3 q = crs(s, e1);
    const double w = dot(d, q) / det;
    if (w < 0 || u + w > 1) continue;
    if (dot(e2, q) / det > 0) ++hits;
  }
  return hits % 2 == 1;
}
