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

}  // namespace scanstation::garment::test
