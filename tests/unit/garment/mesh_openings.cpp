#include "mesh_openings.hpp"

#include <algorithm>
#include <map>

namespace scanstation::garment::test {

std::vector<std::vector<std::uint32_t>> boundaryLoops(const TriangleMesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++uses[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  std::map<std::uint32_t, std::vector<std::uint32_t>> next;
  for (const auto& [e, n] : uses)
    if (n == 1) {
      next[e.first].push_back(e.second);
      next[e.second].push_back(e.first);
    }
  std::vector<std::vector<std::uint32_t>> loops;
  std::map<std::uint32_t, bool> seen;
  for (const auto& [start, _] : next) {
    if (seen[start]) continue;
    std::vector<std::uint32_t> loop, todo{start};
    while (!todo.empty()) {
      const std::uint32_t v = todo.back();
      todo.pop_back();
      if (seen[v]) continue;
      seen[v] = true;
      loop.push_back(v);
      for (std::uint32_t w : next[v]) todo.push_back(w);
    }
    loops.push_back(loop);
  }
  return loops;
}

}  // namespace scanstation::garment::test
