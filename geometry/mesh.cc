// Mesh files (OBJ, STL, PLY through assimp) into validated triangle meshes. All checks happen
// here, once, at load: the rest of the project may assume finite, bounded, solid meshes.
#include "geometry/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "geometry/hull_internal.h"
#include "geometry/polytope.h"

namespace skein::geometry {

MeshLoadError::MeshLoadError(const std::string& path, const std::string& problem)
    : skein::InputError("mesh file '" + path + "': " + problem), path_(path), problem_(problem) {}

double mesh_volume(const TriangleMesh& mesh) {
  // divergence theorem, about the first vertex to limit cancellation
  if (mesh.vertices_m.empty()) return 0.0;
  const Eigen::Vector3d o = mesh.vertices_m.front();
  double v6 = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices_m[t[0]] - o;
    const Eigen::Vector3d b = mesh.vertices_m[t[1]] - o;
    const Eigen::Vector3d c = mesh.vertices_m[t[2]] - o;
    v6 += a.dot(b.cross(c));
  }
  return v6 / 6.0;
}

std::array<Eigen::Vector3d, 2> mesh_bounds(const TriangleMesh& mesh) {
  if (mesh.vertices_m.empty()) throw std::invalid_argument("mesh_bounds: mesh has no vertices");
  Eigen::Vector3d lo = mesh.vertices_m.front(), hi = lo;
  for (const auto& v : mesh.vertices_m) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

namespace {

// The directed edges (a -> b) of every triangle as sorted 64-bit keys: the closure and orientation
// checks are a sort and binary searches, O(E log E) in time and 8 bytes per edge in memory
// (a std::map of pairs was ~100 bytes per edge: 300 MB at a million triangles).
uint64_t edge_key(int a, int b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

std::vector<uint64_t> directed_edges(const TriangleMesh& mesh) {
  std::vector<uint64_t> e;
  e.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) e.push_back(edge_key(t[k], t[(k + 1) % 3]));
  std::sort(e.begin(), e.end());
  return e;
}

using EdgeTriangles = std::vector<std::pair<uint64_t, int>>;

// Every triangle under each of its edges, sorted by edge: directed (a -> b as the triangle runs it)
// or undirected (min, max). The convexity, orientation and body checks are a sort and binary
// searches over it.
EdgeTriangles edge_triangles(const TriangleMesh& mesh, bool directed) {
  EdgeTriangles e;
  e.reserve(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
      e.emplace_back(directed ? edge_key(a, b) : edge_key(std::min(a, b), std::max(a, b)),
                     static_cast<int>(t));
    }
  std::sort(e.begin(), e.end());
  return e;
}

// The first entry of `edges` under `key` (end() if none).
EdgeTriangles::const_iterator first_with(const EdgeTriangles& edges, uint64_t key) {
  const auto it = std::lower_bound(edges.begin(), edges.end(),
                                   std::make_pair(key, std::numeric_limits<int>::min()));
  return it != edges.end() && it->first == key ? it : edges.end();
}

// Directed edges that are not used exactly once, or whose reverse is not used exactly once.
std::size_t bad_edge_count(const std::vector<uint64_t>& sorted) {
  auto count = [&](uint64_t key) {
    const auto [lo, hi] = std::equal_range(sorted.begin(), sorted.end(), key);
    return hi - lo;
  };
  std::size_t bad = 0;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const uint64_t k = sorted[i];
    const uint64_t reverse = (k << 32) | (k >> 32);
    if (j - i != 1 || count(reverse) != 1) ++bad;
    i = j;
  }
  return bad;
}

}  // namespace

bool mesh_is_closed_and_oriented(const TriangleMesh& mesh) {
  // each directed edge exactly once, and its reverse exactly once
  const std::vector<uint64_t> e = directed_edges(mesh);
  return !e.empty() && bad_edge_count(e) == 0;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Matrix3d& R_WB,
                         const Eigen::Vector3d& p_WB, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) {
    throw std::invalid_argument("transformed(TriangleMesh): scale must be > 0, got " +
                                std::to_string(scale));
  }
  TriangleMesh out = mesh;
  for (auto& v : out.vertices_m) v = p_WB + scale * (R_WB * v);
  return out;
}

PlacedVolumes placed_volumes(const MeshLoadResult& loaded, const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || (scale.array() == 0.0).any()) {
    std::ostringstream msg;
    msg << "placed_volumes: scale must be finite and non-zero on every axis, got (" << scale.x()
        << ", " << scale.y() << ", " << scale.z() << ")";
    throw std::invalid_argument(msg.str());
  }
  const double det = std::abs(scale.x() * scale.y() * scale.z());
  PlacedVolumes v;
  v.source_volume_m3 = loaded.source_volume_m3 * det;
  v.hull_volume_m3 = loaded.hull_volume_m3 * det;
  v.volume_growth_fraction = loaded.volume_growth_fraction;
  return v;
}

namespace {

// Weld vertices that are bit-identical (assimp's JoinIdenticalVertices works per mesh and keeps
// vertices that differ only by normal; STL has none of its own), so closure can be checked.
TriangleMesh weld(const std::vector<Eigen::Vector3d>& verts,
                  const std::vector<std::array<int, 3>>& tris) {
  TriangleMesh out;
  std::map<std::array<double, 3>, int> index;
  std::vector<int> remap(verts.size());
  for (std::size_t i = 0; i < verts.size(); ++i) {
    const std::array<double, 3> key{verts[i].x(), verts[i].y(), verts[i].z()};
    auto [it, inserted] = index.emplace(key, static_cast<int>(out.vertices_m.size()));
    if (inserted) out.vertices_m.push_back(verts[i]);
    remap[i] = it->second;
  }
  for (const auto& t : tris) {
    std::array<int, 3> r{remap[t[0]], remap[t[1]], remap[t[2]]};
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;  // zero-area sliver after welding
    out.triangles.push_back(r);
  }
  return out;
}

// A closed, consistently oriented surface is convex iff every edge is convex: the far corner of
// each triangle lies on or below the plane of the triangle across each of its edges (within tol).
// Linear in the triangles (the edge's other triangle is found by a binary search), unlike testing
// every vertex against every hull face. Together with "encloses the hull's volume" this also rules
// out a surface that winds round twice.
bool edges_are_convex(const TriangleMesh& mesh, double tol_m) {
  const EdgeTriangles by_edge = edge_triangles(mesh, /*directed=*/true);
  const auto& V = mesh.vertices_m;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tr = mesh.triangles[t];
    const Eigen::Vector3d n = (V[tr[1]] - V[tr[0]]).cross(V[tr[2]] - V[tr[0]]);
    const double len = n.norm();
    if (!(len > 0)) continue;  // a sliver has no plane; its neighbours' planes decide
    for (int k = 0; k < 3; ++k) {
      // the triangle across edge (a, b) uses (b, a)
      const auto it = first_with(by_edge, edge_key(tr[(k + 1) % 3], tr[k]));
      if (it == by_edge.end()) return false;
      const auto& other = mesh.triangles[static_cast<std::size_t>(it->second)];
      for (int c : other) {
        if (n.dot(V[c] - V[tr[0]]) / len > tol_m) return false;
      }
    }
  }
  return true;
}

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

bool has_extension(const std::string& path, const std::string& ext) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ext;
}

// OBJ 'v x y z [w | r g b]' lines: the first three numbers of each must be finite. Vertices are
// counted from 0 in file order (the file's own 'f' indices count from 1).
void check_obj_vertex_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t line_no = 0, vertex = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::size_t k = line.find_first_not_of(" \t");
    if (k == std::string::npos || line[k] != 'v' || k + 1 >= line.size() ||
        (line[k + 1] != ' ' && line[k + 1] != '\t')) {
      continue;  // not a position ('vn', 'vt', faces, comments, ...)
    }
    // strtod reads "nan", "inf", "-inf", and 1e999 as inf (assimp's float would be inf too)
    const char* c = line.c_str() + k + 1;
    double x[3] = {0.0, 0.0, 0.0};
    bool bad = false;
    for (double& xi : x) {
      char* end = nullptr;
      xi = std::strtod(c, &end);
      if (end == c) break;  // fewer than 3 numbers: assimp reports malformed lines itself
      bad = bad || !std::isfinite(xi);
      c = end;
    }
    if (bad) {
      std::string text = line.substr(k);
      while (!text.empty() && (text.back() == '\r' || text.back() == ' '))
        text.pop_back();  // CRLF files
      throw MeshLoadError(path, "vertex " + std::to_string(vertex) + " (line " +
                                    std::to_string(line_no) + ": '" + text +
                                    "') has a non-finite coordinate (" + fmt(x[0]) + ", " +
                                    fmt(x[1]) + ", " + fmt(x[2]) + ")");
    }
    ++vertex;
  }
}

struct RawMesh {
  std::vector<Eigen::Vector3d> verts;
  std::vector<std::array<int, 3>> tris;
};

// The triangles as assimp reads them (every coordinate checked before any post-processing).
RawMesh read_with_assimp(const std::string& path, const MeshLoadOptions& options) {
  Assimp::Importer importer;
  // triangulate polygons; drop points and lines (a truncated OBJ face line becomes a line or a
  // point, which is then reported as missing triangles, not silently kept).
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* raw = importer.ReadFile(path, 0u);
  if (raw == nullptr) {
    throw MeshLoadError(path, std::string("cannot be read (") + importer.GetErrorString() +
                                  "); truncated or not an OBJ/STL/PLY file?");
  }
  // the raw scene: STL and PLY vertices are in file order (STL: 3 per facet), OBJ's are face
  // corners (its 'v' lines were checked above; this catches any disagreement of the parsers).
  for (unsigned m = 0, base = 0; m < raw->mNumMeshes; base += raw->mMeshes[m]->mNumVertices, ++m) {
    const aiMesh* mesh = raw->mMeshes[m];
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& v = mesh->mVertices[i];
      if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) {
        const std::string where = has_extension(path, ".stl")
                                      ? " (facet " + std::to_string((base + i) / 3) + ", corner " +
                                            std::to_string((base + i) % 3) + ")"
                                  : has_extension(path, ".obj") ? " (counted over face corners)"
                                                                : "";
        throw MeshLoadError(path, "vertex " + std::to_string(base + i) + where +
                                      " has a non-finite coordinate (" + fmt(v.x) + ", " +
                                      fmt(v.y) + ", " + fmt(v.z) + ")");
      }
    }
  }
  const aiScene* scene = importer.ApplyPostProcessing(
      aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr) {
    throw MeshLoadError(path,
                        std::string("cannot be processed (") + importer.GetErrorString() + ")");
  }

  // flatten all meshes of the scene (node transforms ignored: the scenario places the mesh)
  RawMesh out;
  std::vector<Eigen::Vector3d>& verts = out.verts;
  std::vector<std::array<int, 3>>& tris = out.tris;
  std::size_t raw_vertex_count = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const int base = static_cast<int>(verts.size());
    raw_vertex_count += mesh->mNumVertices;
    // STL stores every triangle's corners (assimp keeps them apart by their facet normals), so
    // the reader allows 3 corners per distinct vertex; the distinct count is checked after welding
    if (raw_vertex_count / 3 > options.max_vertices) {
      throw MeshLoadError(path, "more than " + std::to_string(3 * options.max_vertices) +
                                    " vertex records (3 x MeshLoadOptions::max_vertices)");
    }
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& v = mesh->mVertices[i];
      const Eigen::Vector3d p(v.x, v.y, v.z);
      if (!p.allFinite()) {
        throw MeshLoadError(path, "vertex " + std::to_string(verts.size()) +
                                      " has a non-finite coordinate (" + fmt(p.x()) + ", " +
                                      fmt(p.y()) + ", " + fmt(p.z()) + ")");
      }
      verts.push_back(p);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points/lines (already removed by SortByPType)
      for (unsigned k = 0; k < 3; ++k)
        if (face.mIndices[k] >= mesh->mNumVertices)
          throw MeshLoadError(path, "face " + std::to_string(f) + " names vertex " +
                                        std::to_string(face.mIndices[k]) + " of " +
                                        std::to_string(mesh->mNumVertices) + " (corrupt file)");
      tris.push_back({base + static_cast<int>(face.mIndices[0]),
                      base + static_cast<int>(face.mIndices[1]),
                      base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (verts.empty()) throw MeshLoadError(path, "no vertices");
  if (tris.empty()) throw MeshLoadError(path, "no triangles (truncated file?)");
  return out;
}

// What the reader hands back: the welded triangles and their vertices' hull (Qhull's raw
// output), or why Qhull refused them. Both run in the reader's process too, so a stop request or
// the time limit ends them (Qhull takes seconds at 10⁶ points and cannot be interrupted).
struct ReadResult {
  TriangleMesh mesh;
  internal::RawHull hull;
  std::string hull_error;  // non-empty: Qhull failed (flat or degenerate input)
};

ReadResult read_weld_hull(const std::string& path, const MeshLoadOptions& options) {
  const RawMesh raw = read_with_assimp(path, options);
  ReadResult r;
  r.mesh = weld(raw.verts, raw.tris);
  if (r.mesh.vertices_m.size() >= 4 && r.mesh.vertices_m.size() <= options.max_vertices) {
    try {
      r.hull = internal::qhull_3d(r.mesh.vertices_m);
    } catch (const std::invalid_argument& e) {
      r.hull_error = e.what();
    }
  }
  return r;
}

// The reader's answer as bytes: plain arrays, each preceded by its length.
template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void put_vector(std::string& out, const std::vector<T>& v) {
  put<uint64_t>(out, v.size());
  if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

std::string serialize(const ReadResult& r) {
  std::vector<int> counts, indices;
  for (const auto& f : r.hull.facet_vertices) {
    counts.push_back(static_cast<int>(f.size()));
    indices.insert(indices.end(), f.begin(), f.end());
  }
  std::string out;
  out.reserve(r.mesh.vertices_m.size() * 24 + r.mesh.triangles.size() * 12 +
              r.hull.normals.size() * 32 + r.hull.vertices.size() * 24 + indices.size() * 4 + 256);
  put_vector(out, r.mesh.vertices_m);
  put_vector(out, r.mesh.triangles);
  put_vector(out, r.hull.normals);
  put_vector(out, r.hull.offsets);
  put_vector(out, r.hull.vertices);
  put_vector(out, counts);
  put_vector(out, indices);
  put_vector(out, std::vector<char>(r.hull_error.begin(), r.hull_error.end()));
  return out;
}

// Reads what serialize wrote; false if the bytes end early or a length does not fit them.
class Bytes {
 public:
  explicit Bytes(const std::string& b, std::size_t at = 0) : b_(b), at_(at) {}
  template <class T>
  bool get(T& v) {
    if (at_ + sizeof v > b_.size()) return false;
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return true;
  }
  template <class T>
  bool get_vector(std::vector<T>& v) {
    uint64_t n = 0;
    if (!get(n) || n > (b_.size() - at_) / sizeof(T)) return false;
    v.resize(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), b_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return true;
  }

 private:
  const std::string& b_;
  std::size_t at_;
};

bool deserialize(const std::string& bytes, std::size_t at, ReadResult& r) {
  Bytes in(bytes, at);
  std::vector<int> counts, indices;
  std::vector<char> err;
  if (!(in.get_vector(r.mesh.vertices_m) && in.get_vector(r.mesh.triangles) &&
        in.get_vector(r.hull.normals) && in.get_vector(r.hull.offsets) &&
        in.get_vector(r.hull.vertices) && in.get_vector(counts) && in.get_vector(indices) &&
        in.get_vector(err)))
    return false;
  const auto nv = static_cast<int>(r.mesh.vertices_m.size());
  for (const auto& t : r.mesh.triangles)
    for (int i : t)
      if (i < 0 || i >= nv) return false;
  if (r.hull.offsets.size() != r.hull.normals.size() || counts.size() != r.hull.normals.size())
    return false;
  std::size_t k = 0;
  const auto hv = static_cast<int>(r.hull.vertices.size());
  for (int c : counts) {
    if (c < 0 || k + static_cast<std::size_t>(c) > indices.size()) return false;
    std::vector<int> f(
        indices.begin() + static_cast<std::ptrdiff_t>(k),
        indices.begin() + static_cast<std::ptrdiff_t>(k + static_cast<std::size_t>(c)));
    for (int i : f)
      if (i < 0 || i >= hv) return false;
    r.hull.facet_vertices.push_back(std::move(f));
    k += static_cast<std::size_t>(c);
  }
  r.hull_error.assign(err.begin(), err.end());
  return true;
}

// assimp is a large parser of hostile bytes: on malformed PLY files Debian's 5.2 aborts on an
// internal assertion, loops forever, or reads freed memory (docs/fuzzing.md). It therefore runs in
// a child process with a time limit, and only plain arrays come back through a pipe: a crash or a
// hang of the reader is a refusal of the file, never of the run. (Scenario loading is
// single-threaded, so forking here is safe.)
// Shorter than the fuzz regression driver's 10 s per input, so the reader is always the one that
// stops a hung read.
// A large file gets more: one more second per MB (a 1 M-triangle binary STL, 50 MB, is read,
// welded and hulled in ~9 s here, ~20 s on a loaded machine; the limit is 55 s), so the limit
// stops a hang, not a big mesh on a busy machine (a stop request ends it at any time).
constexpr int kReaderTimeoutS = 5;
constexpr std::uintmax_t kReaderBytesPerExtraS = 1u << 20;

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

ReadResult read_isolated(const std::string& path, const MeshLoadOptions& options,
                         std::uintmax_t file_bytes) {
  int fds[2];
  if (::pipe(fds) != 0) return read_weld_hull(path, options);  // no pipe: read in-process
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return read_weld_hull(path, options);
  }
  if (pid == 0) {
    // a reader whose parent is gone (killed, or timed out itself) must not live on
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() == 1) ::_exit(4);
    ::close(fds[0]);
    std::string msg;
    ReadResult m;
    char status = 0;
    try {
      m = read_weld_hull(path, options);
    } catch (const MeshLoadError& e) {
      status = 1;
      msg = e.problem();
    } catch (const std::exception& e) {
      status = 1;
      msg = std::string("cannot be read: ") + e.what();
    }
    bool ok = write_all(fds[1], &status, 1);
    if (status) {
      const uint64_t n = msg.size();
      ok = ok && write_all(fds[1], &n, sizeof n) && write_all(fds[1], msg.data(), msg.size());
    } else {
      // one buffer, written in large pieces (a write per vertex was millions of system calls)
      const std::string out = serialize(m);
      m = ReadResult{};
      ok = ok && write_all(fds[1], out.data(), out.size());
    }
    ::close(fds[1]);
    ::_exit(ok ? 0 : 3);
  }
  ::close(fds[1]);
  // read everything the child sends, within the time limit
  std::string bytes;
  const long timeout_s = kReaderTimeoutS + static_cast<long>(file_bytes / kReaderBytesPerExtraS);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  bool timed_out = false, stopped = false;
  std::vector<char> buf(std::size_t{1} << 20);
  for (;;) {
    if (options.stop.requested()) {
      stopped = true;
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    // short waits, so a stop request is seen within 0.1 s
    pollfd pfd{fds[0], POLLIN, 0};
    const int r = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(left.count(), 100)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (r == 0) continue;
    const ssize_t n = ::read(fds[0], buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // end of the child's output
    bytes.append(buf.data(), static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out || stopped) ::kill(pid, SIGKILL);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  if (stopped) throw Interrupted("reading mesh file '" + path + "'");
  if (timed_out)
    throw MeshLoadError(path, "the mesh reader (assimp) did not finish within " +
                                  std::to_string(timeout_s) + " s on this file (" +
                                  std::to_string(file_bytes) + " bytes): malformed or truncated?");
  if (WIFSIGNALED(st))
    throw MeshLoadError(path, "the mesh reader (assimp) crashed on this file (signal " +
                                  std::to_string(WTERMSIG(st)) + "): malformed or truncated?");
  std::size_t at = 0;
  auto take = [&](void* dst, std::size_t n) {
    if (at + n > bytes.size()) return false;
    std::memcpy(dst, bytes.data() + at, n);
    at += n;
    return true;
  };
  char status = 0;
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0 || !take(&status, 1))
    throw MeshLoadError(path, "the mesh reader (assimp) failed on this file (exit " +
                                  std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) +
                                  "): malformed or truncated?");
  if (status) {
    uint64_t n = 0;
    std::string msg;
    if (take(&n, sizeof n) && n <= bytes.size()) {
      msg.resize(n);
      take(msg.data(), n);
    }
    throw MeshLoadError(path, msg);
  }
  ReadResult m;
  if (!deserialize(bytes, at, m))
    throw MeshLoadError(path, "the mesh reader (assimp) returned a truncated answer");
  return m;
}

}  // namespace

namespace {

// Small cracks (issue 24: a scan or an export with a missing triangle or a slit): the loops of
// boundary edges (edges of exactly one triangle) are closed — one triangle for a 3-edge loop, else
// a fan about the loop's centroid (a new vertex, inside the hull of the loop's vertices, so the
// mesh's hull is unchanged) — wound against the triangle on the loop's first edge
// (orient_consistently settles the rest), if the new surface is at most kCrackAreaFraction of the
// mesh's: a crack, not a missing side (a box without its top, a file cut short). Nothing changes,
// and the result says why, when the boundary is not a set of simple loops (a vertex on more than
// two boundary edges, an edge of three triangles) or the openings are larger than that.
constexpr double kCrackAreaFraction = 0.01;

struct HoleFilling {
  int holes = 0;                   // loops closed (0: nothing changed)
  double largest_m = 0.0;          // the largest loop's perimeter (closed or not)
  double new_area_m2 = 0.0;        // the surface the new triangles add
  std::string not_filled_because;  // empty when every loop was closed
};

HoleFilling close_small_holes(TriangleMesh& mesh) {
  HoleFilling out;
  const EdgeTriangles by_edge = edge_triangles(mesh, /*directed=*/false);
  // boundary edges (one triangle) and the vertices' boundary neighbours
  std::vector<std::pair<int, int>> boundary;  // (a, b) as the triangle runs it
  for (std::size_t i = 0; i < by_edge.size();) {
    std::size_t j = i;
    while (j < by_edge.size() && by_edge[j].first == by_edge[i].first) ++j;
    if (j - i > 2) {
      out.not_filled_because = "an edge is shared by more than two triangles";
      return out;
    }
    if (j - i == 1) {
      const auto& t = mesh.triangles[static_cast<std::size_t>(by_edge[i].second)];
      const int lo = static_cast<int>(by_edge[i].first >> 32),
                hi = static_cast<int>(by_edge[i].first & 0xffffffffu);
      bool runs_lo_hi = false;
      for (int k = 0; k < 3; ++k) runs_lo_hi = runs_lo_hi || (t[k] == lo && t[(k + 1) % 3] == hi);
      boundary.emplace_back(runs_lo_hi ? lo : hi, runs_lo_hi ? hi : lo);
    }
    i = j;
  }
  if (boundary.empty()) return out;
  std::map<int, std::vector<std::size_t>> at;  // vertex -> its boundary edges
  for (std::size_t e = 0; e < boundary.size(); ++e) {
    at[boundary[e].first].push_back(e);
    at[boundary[e].second].push_back(e);
  }
  for (const auto& [v, es] : at)
    if (es.size() != 2) {
      out.not_filled_because = "vertex " + std::to_string(v) + " is on " +
                               std::to_string(es.size()) + " open edges (not a simple loop)";
      return out;
    }
  // walk each loop from its first edge, in that edge's direction
  std::vector<char> used(boundary.size(), 0);
  std::vector<std::vector<int>> loops;
  for (std::size_t e0 = 0; e0 < boundary.size(); ++e0) {
    if (used[e0]) continue;
    std::vector<int> loop{boundary[e0].first};
    int v = boundary[e0].second;
    used[e0] = 1;
    while (v != loop.front()) {
      loop.push_back(v);
      const auto& es = at[v];
      const std::size_t e = used[es[0]] ? es[1] : es[0];
      if (used[e]) break;
      used[e] = 1;
      v = boundary[e].first == v ? boundary[e].second : boundary[e].first;
    }
    double perimeter = 0.0;
    for (std::size_t k = 0; k < loop.size(); ++k)
      perimeter += (mesh.vertices_m[static_cast<std::size_t>(loop[(k + 1) % loop.size()])] -
                    mesh.vertices_m[static_cast<std::size_t>(loop[k])])
                       .norm();
    out.largest_m = std::max(out.largest_m, perimeter);
    loops.push_back(std::move(loop));
  }
  // the new triangles (one for a 3-edge loop, else a fan about the loop's centroid), wound
  // against the loop (it runs as the boundary triangles run their edges)
  std::vector<Eigen::Vector3d> centres;
  std::vector<std::array<int, 3>> fill;
  const int first_new = static_cast<int>(mesh.vertices_m.size());
  const auto vertex = [&](int i) -> const Eigen::Vector3d& {
    return i < first_new ? mesh.vertices_m[static_cast<std::size_t>(i)]
                         : centres[static_cast<std::size_t>(i - first_new)];
  };
  for (const auto& loop : loops) {
    if (loop.size() == 3) {
      fill.push_back({loop[1], loop[0], loop[2]});
      continue;
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int v : loop) c += mesh.vertices_m[static_cast<std::size_t>(v)];
    centres.push_back(c / static_cast<double>(loop.size()));
    const int ci = first_new + static_cast<int>(centres.size()) - 1;
    for (std::size_t k = 0; k < loop.size(); ++k)
      fill.push_back({loop[(k + 1) % loop.size()], loop[k], ci});
  }
  // a crack, not an opening: the new surface is at most kCrackAreaFraction of the old
  const auto area = [&](const std::array<int, 3>& t) {
    return 0.5 * (vertex(t[1]) - vertex(t[0])).cross(vertex(t[2]) - vertex(t[0])).norm();
  };
  double old_area = 0.0, new_area = 0.0;
  for (const auto& t : mesh.triangles) old_area += area(t);
  for (const auto& t : fill) new_area += area(t);
  if (!(new_area <= kCrackAreaFraction * old_area)) {
    out.not_filled_because = std::to_string(loops.size()) +
                             (loops.size() == 1 ? " opening" : " openings") + " (the largest " +
                             fmt(out.largest_m) + " m round) would need " + fmt(new_area) +
                             " m² of new surface, more than " + fmt(100 * kCrackAreaFraction) +
                             " % of its " + fmt(old_area) + " m²: not cracks";
    return out;
  }
  mesh.vertices_m.insert(mesh.vertices_m.end(), centres.begin(), centres.end());
  mesh.triangles.insert(mesh.triangles.end(), fill.begin(), fill.end());
  out.holes = static_cast<int>(loops.size());
  out.new_area_m2 = new_area;
  return out;
}

// The surface's triangles made consistently oriented where it is a closed 2-manifold whose
// winding is mixed (a CAD export): every undirected edge in exactly two triangles. A breadth-first
// walk over edge neighbours flips each triangle to run its shared edge opposite to the triangle it
// was reached from (linear in the triangles: sorted undirected edge keys). Returns the number of
// triangles flipped, or −1 (nothing changed) if the surface is not such a manifold or a component
// is not orientable.
long orient_consistently(TriangleMesh& mesh) {
  const std::size_t T = mesh.triangles.size();
  const EdgeTriangles by_edge = edge_triangles(mesh, /*directed=*/false);
  for (std::size_t i = 0; i < by_edge.size(); i += 2)
    if (i + 1 >= by_edge.size() || by_edge[i].first != by_edge[i + 1].first ||
        (i + 2 < by_edge.size() && by_edge[i + 2].first == by_edge[i].first))
      return -1;
  // the other triangle on edge (a, b): every edge has exactly two (checked above)
  auto other = [&](int a, int b, int t) {
    const auto it = first_with(by_edge, edge_key(std::min(a, b), std::max(a, b)));
    return it->second == t ? (it + 1)->second : it->second;
  };
  std::vector<char> seen(T, 0);
  std::vector<std::array<int, 3>> out = mesh.triangles;
  long flipped = 0;
  std::vector<int> queue;
  for (std::size_t start = 0; start < T; ++start) {
    if (seen[start]) continue;
    seen[start] = 1;
    queue.assign(1, static_cast<int>(start));
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int t = queue[q];
      const auto tr = out[static_cast<std::size_t>(t)];  // as oriented now
      for (int k = 0; k < 3; ++k) {
        const int a = tr[k], b = tr[(k + 1) % 3];
        const int n = other(a, b, t);
        // the neighbour must run b -> a, as it is in `out`
        const auto& nt = out[static_cast<std::size_t>(n)];
        bool runs_ab = false;
        for (int j = 0; j < 3; ++j) runs_ab = runs_ab || (nt[j] == a && nt[(j + 1) % 3] == b);
        if (!seen[static_cast<std::size_t>(n)]) {
          seen[static_cast<std::size_t>(n)] = 1;
          if (runs_ab) {
            std::swap(out[static_cast<std::size_t>(n)][1], out[static_cast<std::size_t>(n)][2]);
            ++flipped;
          }
          queue.push_back(n);
        } else if (runs_ab) {
          return -1;  // a Möbius-like component: no consistent orientation
        }
      }
    }
  }
  mesh.triangles = std::move(out);
  return flipped;
}

// Each triangle's body (0, 1, ... in the order of their first triangle) and the number of bodies.
// Triangles are joined across an edge that exactly two triangles use (a manifold edge), so bodies
// that only touch — a shared corner, or an edge used by four triangles where a beam sits on a
// post — come apart.
std::pair<std::vector<int>, int> body_labels(const TriangleMesh& mesh) {
  const std::size_t T = mesh.triangles.size();
  const EdgeTriangles by_edge = edge_triangles(mesh, /*directed=*/false);
  std::vector<int> parent(T);
  for (std::size_t i = 0; i < T; ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      x = parent[static_cast<std::size_t>(x)];
    }
    return x;
  };
  for (std::size_t i = 0; i < by_edge.size();) {
    std::size_t j = i;
    while (j < by_edge.size() && by_edge[j].first == by_edge[i].first) ++j;
    if (j - i == 2) {
      const int a = find(by_edge[i].second), b = find(by_edge[i + 1].second);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
    i = j;
  }
  std::vector<int> label_of_root(T, -1), label(T);
  int count = 0;
  for (std::size_t t = 0; t < T; ++t) {
    int& l = label_of_root[static_cast<std::size_t>(find(static_cast<int>(t)))];
    if (l < 0) l = count++;
    label[t] = l;
  }
  return {std::move(label), count};
}

// The bodies as meshes of their own, vertices renumbered per body in the order first used (one
// index array over the vertices, reset after each body: linear in the triangles).
std::vector<TriangleMesh> split_bodies(const TriangleMesh& mesh, const std::vector<int>& label,
                                       int count) {
  std::vector<std::vector<int>> triangles_of(static_cast<std::size_t>(count));
  for (std::size_t t = 0; t < label.size(); ++t)
    triangles_of[static_cast<std::size_t>(label[t])].push_back(static_cast<int>(t));
  std::vector<int> new_index(mesh.vertices_m.size(), -1);
  std::vector<TriangleMesh> bodies(static_cast<std::size_t>(count));
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    TriangleMesh& m = bodies[b];
    std::vector<int> used;
    for (const int t : triangles_of[b]) {
      std::array<int, 3> r{};
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.triangles[static_cast<std::size_t>(t)][k];
        int& ni = new_index[static_cast<std::size_t>(v)];
        if (ni < 0) {
          ni = static_cast<int>(m.vertices_m.size());
          m.vertices_m.push_back(mesh.vertices_m[static_cast<std::size_t>(v)]);
          used.push_back(v);
        }
        r[k] = ni;
      }
      m.triangles.push_back(r);
    }
    for (const int v : used) new_index[static_cast<std::size_t>(v)] = -1;
  }
  return bodies;
}

// The file read and checked as a whole: the welded triangles and Qhull's answer for them.
ReadResult read_checked(const std::string& path, const MeshLoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw MeshLoadError(path, "no such file");
  const auto size = fs::file_size(path, ec);
  if (ec || size == 0) throw MeshLoadError(path, "file is empty");
  if (size > options.max_file_bytes)
    throw MeshLoadError(path, std::to_string(size) + " bytes exceeds the limit of " +
                                  std::to_string(options.max_file_bytes) +
                                  " bytes (MeshLoadOptions::max_file_bytes)");

  // every coordinate is checked as read, before any post-processing: joining identical vertices
  // compares positions, and a NaN compares unequal to everything, so after joining it may be
  // merged away or kept depending on the face order. OBJ first, by our own scan of its 'v'
  // lines, so the message names the file's vertex (assimp unrolls OBJ faces into corners).
  if (has_extension(path, ".obj")) check_obj_vertex_lines(path);
  ReadResult read = read_isolated(path, options, size);
  options.stop.check("loading mesh file '" + path + "'");
  const TriangleMesh& m = read.mesh;
  if (m.vertices_m.size() > options.max_vertices)
    throw MeshLoadError(
        path, std::to_string(m.vertices_m.size()) + " distinct vertices exceeds the limit of " +
                  std::to_string(options.max_vertices) + " (MeshLoadOptions::max_vertices)");
  const auto [lo, hi] = mesh_bounds(m);
  const double extent = (hi - lo).maxCoeff();
  if (extent > options.max_extent_m) {
    throw MeshLoadError(path, "extent " + fmt(extent) + " m exceeds the limit of " +
                                  fmt(options.max_extent_m) + " m (MeshLoadOptions::max_extent_m)");
  }
  return read;
}

// Everything after reading, for the whole file or one of its bodies (`body`: "" or "body 2 of
// 3", named in every message): orientation, the hull, convexity, the hull in place of a
// non-convex solid.
MeshLoadResult finish_load(const std::string& path, const std::string& body, TriangleMesh source,
                           const std::function<ConvexPolytope(const TriangleMesh&)>& make_hull,
                           const MeshLoadOptions& options) {
  const std::string stage = "loading mesh file '" + path + "'";
  const std::string what = body.empty() ? "" : body + ": ";
  const std::string named = "mesh file '" + path + "'" + (body.empty() ? "" : " " + body);
  MeshLoadResult r;
  r.source_mesh = std::move(source);
  if (r.source_mesh.vertices_m.size() < 4) {
    throw MeshLoadError(path, what + "only " + std::to_string(r.source_mesh.vertices_m.size()) +
                                  " distinct vertices; a solid needs at least 4 non-coplanar ones");
  }
  const auto [lo, hi] = mesh_bounds(r.source_mesh);

  // the hull: this also rejects flat (coplanar) and collinear vertex sets.
  options.stop.check(stage);
  ConvexPolytope hull = [&] {
    try {
      return make_hull(r.source_mesh);
    } catch (const std::invalid_argument& e) {
      throw MeshLoadError(path, what + "degenerate geometry, no volume: " + e.what());
    }
  }();
  r.hull_volume_m3 = hull.volume();
  r.hull = std::make_shared<const ConvexPolytope>(hull);

  options.stop.check(stage);
  bool closed = mesh_is_closed_and_oriented(r.source_mesh);
  std::string not_closed_because;
  if (!closed) {
    // small cracks are closed first (the orientation repair needs a closed surface)
    const HoleFilling filled = close_small_holes(r.source_mesh);
    not_closed_because = filled.not_filled_because;
    if (filled.holes > 0) {
      closed = mesh_is_closed_and_oriented(r.source_mesh);
      r.warnings.push_back(named + ": " + std::to_string(filled.holes) +
                           (filled.holes == 1 ? " crack" : " cracks") +
                           " (open edge loops, the largest " + fmt(filled.largest_m) +
                           " m round) closed with new triangles (" + fmt(filled.new_area_m2) +
                           " m² of surface added)");
    }
  }
  if (!closed) {
    // a closed surface whose triangles are wound both ways (a CAD export) is repaired
    const long flipped = orient_consistently(r.source_mesh);
    if (flipped > 0) {
      closed = mesh_is_closed_and_oriented(r.source_mesh);
      r.warnings.push_back(named + ": " + std::to_string(flipped) +
                           " triangles were wound against their neighbours; re-oriented");
    }
  }
  if (!closed && options.make_convex && options.require_closed) {
    throw MeshLoadError(
        path,
        what + "not a closed, consistently oriented surface (" +
            std::to_string(bad_edge_count(directed_edges(r.source_mesh))) +
            " edges without exactly one opposite; truncated file or not a solid?" +
            (not_closed_because.empty() ? std::string() : "; not repaired: " + not_closed_because) +
            ")");
  }
  const double diag = (hi - lo).norm();
  if (closed) {
    r.source_volume_m3 = mesh_volume(r.source_mesh);
    if (r.source_volume_m3 < 0) {
      // consistently oriented but inside-out: flip rather than refuse (a common export slip)
      for (auto& t : r.source_mesh.triangles) std::swap(t[1], t[2]);
      r.source_volume_m3 = -r.source_volume_m3;
      r.flipped_inwards = true;
      r.warnings.push_back(named + ": triangles were oriented inwards; flipped");
    }
  }
  // convex iff closed, every edge convex (no vertex inside the hull: a dent has a reflex edge),
  // and it encloses the hull's volume
  r.source_was_convex = closed &&
                        edges_are_convex(r.source_mesh, options.convexity_rel_tol * diag) &&
                        std::abs(r.hull_volume_m3 - r.source_volume_m3) <=
                            options.convexity_rel_tol * r.hull_volume_m3;
  if (closed && r.source_volume_m3 > 0) {
    r.volume_growth_fraction =
        r.source_was_convex ? 0.0 : (r.hull_volume_m3 - r.source_volume_m3) / r.source_volume_m3;
  } else {
    r.volume_growth_fraction = std::numeric_limits<double>::infinity();
  }

  if (!r.source_was_convex) {
    std::string why = closed ? "is not convex" : "is not a closed, consistently oriented surface";
    if (options.make_convex) {
      r.hulled = true;
      r.mesh = hull.mesh();
      std::string growth =
          closed ? "volume grew by " + fmt(100.0 * r.volume_growth_fraction) + "% (" +
                       fmt(r.source_volume_m3) + " -> " + fmt(r.hull_volume_m3) + " m^3)"
                 : "hull volume " + fmt(r.hull_volume_m3) + " m^3 (source encloses no volume)";
      r.warnings.push_back(named + " " + why + "; replaced by its convex hull: " + growth);
    } else {
      r.mesh = r.source_mesh;
      r.warnings.push_back(named + " " + why + " (kept as authored: make_convex = false)");
    }
  } else {
    r.mesh = r.source_mesh;
  }
  return r;
}

// The file as one solid, with the hull its reader computed.
MeshLoadResult whole_file(const std::string& path, ReadResult read,
                          const MeshLoadOptions& options) {
  const internal::RawHull raw = std::move(read.hull);
  const std::string err = read.hull_error;
  return finish_load(
      path, "", std::move(read.mesh),
      [&](const TriangleMesh& m) { return ConvexPolytope::from_mesh_hull(m, raw, err); }, options);
}

}  // namespace

MeshLoadResult load_mesh(const std::string& path, const MeshLoadOptions& options) {
  ReadResult read = read_checked(path, options);
  return whole_file(path, std::move(read), options);
}

std::vector<MeshLoadResult> load_mesh_bodies(const std::string& path,
                                             const MeshLoadOptions& options) {
  ReadResult read = read_checked(path, options);
  const auto [label, count] = body_labels(read.mesh);
  if (count <= 1) {
    std::vector<MeshLoadResult> one;
    one.push_back(whole_file(path, std::move(read), options));
    return one;
  }
  // counted before any body is copied: a file of a million loose triangles is refused cheaply
  if (static_cast<std::size_t>(count) > options.max_bodies)
    throw MeshLoadError(path, std::to_string(count) + " separate bodies; at most " +
                                  std::to_string(options.max_bodies) +
                                  " pieces per obstacle (MeshLoadOptions::max_bodies)");
  const std::vector<TriangleMesh> bodies = split_bodies(read.mesh, label, count);
  std::vector<MeshLoadResult> out;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const std::string label =
        "body " + std::to_string(b + 1) + " of " + std::to_string(bodies.size());
    const TriangleMesh& m = bodies[b];
    out.push_back(finish_load(
        path, label, m, [](const TriangleMesh& b) { return ConvexPolytope::from_mesh(b); },
        options));
  }
  return out;
}

}  // namespace skein::geometry
