#include "fitting_bodies.hpp"

#include <map>

#include "scan_fixtures.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation::garment::test {

FittingBody& fittingBody(const std::string& name) {
  static std::map<std::string, FittingBody> bodies;
  auto found = bodies.find(name);
  if (found != bodies.end()) return found->second;
  FittingBody& b = bodies[name];
  const bool scanned = name.starts_with("scan:");
  const std::string bodyName = scanned ? name.substr(5) : name;
  const TriangleMesh mesh = readObj(std::string(SCANSTATION_SOURCE_DIR "/tests/data/bodies/") + bodyName + "/body.obj").value();
  if (scanned) {
    const RigDefinition rig = loadRigToml(SCANSTATION_SOURCE_DIR "/config/rigs/tc2-12-test.toml").value();
    const auto scene = SynthScene::create(mesh, 700).value();
    const PointCloud cloud = ScanProcessor(rig).process(scanstation::test::synthesiseCaptures(rig, scene, {}).value()).value().cloud;
    b.body = body::buildSemanticBody(*body::cloudSections(cloud).value(), {}).value();
  } else {
    b.body = body::buildSemanticBody(*body::meshSections(mesh).value(), {}).value();
  }
  b.levels = bodyLevels(body::keyLevelsOf(b.body.segmentation), b.body.measurements).value();
  b.form.emplace(DressForm::create(b.body.surface, b.levels).value());
  return b;
}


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
