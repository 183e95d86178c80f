#include "scanstation/mesh/mesh_topology.hpp"

// Why not OpenMesh, the project's connectivity library: its half-edge structure only holds
// oriented 2-manifolds, so PolyConnectivity::add_face refuses a face that would break that, and
// the refusal is the same ("complex edge") for a third face on an edge and for a face merely
// flipped against its neighbour; which face is refused depends on the order of insertion; and a
// vertex where two closed fans meet (two tetrahedra sharing a corner) is refused face by face
// ("complex vertex") while is_manifold() still calls every accepted vertex manifold. Counting
// from sorted half-edges and per-vertex fans below is exact, order-independent and a few dozen
// lines, so this file needs no OpenMesh.

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <vector>

namespace scanstation {
namespace {

using Triangle = std::array<std::uint32_t, 3>;

// Union-find with path halving: components over the mesh and fans around one vertex.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n = 0) { reset(n); }
  void reset(std::size_t n) {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), std::uint32_t{0});
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) { parent_[find(b)] = find(a); }

 private:
  std::vector<std::uint32_t> parent_;
};

bool inRange(const Triangle& t, std::size_t vertexCount) {
  return t[0] < vertexCount && t[1] < vertexCount && t[2] < vertexCount;
}

// Three distinct in-range corners: a triangle that has three proper edges.
bool proper(const Triangle& t, std::size_t vertexCount) {
  return inRange(t, vertexCount) && t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
}

bool zeroArea(const TriangleMesh& mesh, const Triangle& t) {
  // In double, so that only truly collinear float corners come out as exactly zero.
  const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
  const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
  const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
  return (b - a).cross(c - a).squaredNorm() == 0.0;
}

// One directed edge of a triangle, keyed by its undirected edge.
struct HalfEdge {
  std::uint64_t key;  // (smaller index << 32) | larger index
  bool ascending;     // traversed from the smaller index to the larger
};

std::string counted(std::size_t n, const char* singular, const char* plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

}  // namespace

bool MeshTopologyReport::closedOrientedManifold() const {
  return faces > 0 && boundaryEdges == 0 && nonManifoldEdges == 0 && nonManifoldVertices == 0 &&
         inconsistentEdges == 0 && degenerateFaces == 0;
}

std::string MeshTopologyReport::describe() const {
  if (faces == 0) return "empty mesh";
  std::string line;
  if (closedOrientedManifold()) {
    // Each closed orientable component has Euler characteristic 2 - 2 * genus.
    const long genus = (2 * static_cast<long>(components) - eulerCharacteristic) / 2;
    line = "closed oriented 2-manifold, genus " + std::to_string(genus);
    if (components > 1) line += " in all";
  } else {
    const auto add = [&line](std::size_t n, const char* singular, const char* plural) {
      if (n == 0) return;
      if (!line.empty()) line += ", ";
      line += counted(n, singular, plural);
    };
    add(boundaryEdges, "boundary edge", "boundary edges");
    add(nonManifoldEdges, "non-manifold edge", "non-manifold edges");
    add(nonManifoldVertices, "non-manifold vertex", "non-manifold vertices");
    add(inconsistentEdges, "inconsistently oriented edge", "inconsistently oriented edges");
    add(degenerateFaces, "degenerate face", "degenerate faces");
  }
  if (components > 1) line += ", " + counted(components, "component", "components");
  return line;
}

MeshTopologyReport analyseTopology(const TriangleMesh& mesh) {
  const std::size_t vertexCount = mesh.vertices.size();
  MeshTopologyReport report;
  report.faces = mesh.triangles.size();

  // Half-edges of the proper triangles, sorted so that the faces of one edge sit together.
  std::vector<HalfEdge> halfEdges;
  halfEdges.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    if (!proper(t, vertexCount)) {
      ++report.degenerateFaces;
      continue;
    }
    if (zeroArea(mesh, t)) ++report.degenerateFaces;  // still topologically a triangle
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t from = t[i], to = t[(i + 1) % 3];
      const std::uint64_t lo = std::min(from, to), hi = std::max(from, to);
      halfEdges.push_back({(lo << 32) | hi, from < to});
    }
  }
  std::sort(halfEdges.begin(), halfEdges.end(), [](const HalfEdge& a, const HalfEdge& b) { return a.key < b.key; });
  for (std::size_t begin = 0; begin < halfEdges.size();) {
    std::size_t end = begin;
    std::size_t ascending = 0;
    while (end < halfEdges.size() && halfEdges[end].key == halfEdges[begin].key)
      ascending += halfEdges[end++].ascending;
    const std::size_t faceCount = end - begin;
    ++report.edges;
    if (faceCount == 1) ++report.boundaryEdges;
    if (faceCount >= 3) ++report.nonManifoldEdges;
    // Two faces agree on orientation when they traverse their edge in opposite directions.
    if (faceCount == 2 && ascending != 1) ++report.inconsistentEdges;
    begin = end;
  }

  // Faces around each vertex (compressed rows), and components through shared vertices.
  std::vector<std::uint32_t> firstFace(vertexCount + 1, 0);
  DisjointSets components(vertexCount);
  std::vector<bool> used(vertexCount, false);
  for (const auto& t : mesh.triangles) {
    if (!inRange(t, vertexCount)) continue;
    for (auto v : t) used[v] = true;
    components.unite(t[0], t[1]);
    components.unite(t[0], t[2]);
    if (!proper(t, vertexCount)) continue;
    for (auto v : t) ++firstFace[v + 1];
  }
  std::partial_sum(firstFace.begin(), firstFace.end(), firstFace.begin());
  std::vector<std::uint32_t> incident(firstFace.back());
  {
    std::vector<std::uint32_t> next(firstFace.begin(), firstFace.end() - 1);
    for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
      if (!proper(mesh.triangles[f], vertexCount)) continue;
      for (auto v : mesh.triangles[f]) incident[next[v]++] = f;
    }
  }

  // A vertex is manifold when its faces form one fan: every two of them joined by a chain of
  // faces that share an edge at the vertex, i.e. share a second corner. A disc, an open fan at a
  // boundary and the faces around a non-manifold edge all pass; two fans touching at the vertex
  // (a bow-tie, or two closed surfaces sharing one corner) do not.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> otherCorners;  // (other corner, local face)
  DisjointSets fan;
  for (std::uint32_t v = 0; v < vertexCount; ++v) {
    if (!used[v]) continue;
    ++report.vertices;
    if (components.find(v) == v) ++report.components;
    const std::uint32_t begin = firstFace[v], count = firstFace[v + 1] - begin;
    if (count < 2) continue;
    otherCorners.clear();
    for (std::uint32_t i = 0; i < count; ++i) {
      for (auto corner : mesh.triangles[incident[begin + i]])
        if (corner != v) otherCorners.emplace_back(corner, i);
    }
    std::sort(otherCorners.begin(), otherCorners.end());
    fan.reset(count);
    for (std::size_t k = 1; k < otherCorners.size(); ++k)
      if (otherCorners[k].first == otherCorners[k - 1].first)
        fan.unite(otherCorners[k - 1].second, otherCorners[k].second);
    for (std::uint32_t i = 1; i < count; ++i) {
      if (fan.find(i) != fan.find(0)) {
        ++report.nonManifoldVertices;
        break;
      }
    }
  }

  report.eulerCharacteristic =
      static_cast<long>(report.vertices) - static_cast<long>(report.edges) + static_cast<long>(report.faces);
  return report;
}

double enclosedVolume(const TriangleMesh& mesh) {
  // Sum of the signed volumes of the tetrahedra (origin, a, b, c).
  double sixTimesVolume = 0;
  for (const auto& t : mesh.triangles) {
    if (!inRange(t, mesh.vertices.size())) continue;
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    sixTimesVolume += a.dot(b.cross(c));
  }
  return sixTimesVolume / 6.0;
}

}  // namespace scanstation
