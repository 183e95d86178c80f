#include "scanstation/server/body_glb.hpp"

#include "scanstation/io/scene_export.hpp"

namespace scanstation::server {
namespace {

// Muted, distinct colours, the same for the left and right of a pair but a shade apart, so
// that the segmentation can be read on the kiosk at a glance. In the BodyPart order.
constexpr std::array<std::array<float, 4>, body::bodyPartCount> kPartColours = {{
    {0.85f, 0.65f, 0.55f, 1.0f},  // head
    {0.45f, 0.60f, 0.80f, 1.0f},  // chest
    {0.40f, 0.70f, 0.55f, 1.0f},  // torso
    {0.80f, 0.55f, 0.35f, 1.0f},  // left arm
    {0.70f, 0.45f, 0.30f, 1.0f},  // right arm
    {0.60f, 0.50f, 0.75f, 1.0f},  // left leg
    {0.50f, 0.40f, 0.65f, 1.0f},  // right leg
}};

}  // namespace

SceneMesh bodySceneMesh(const body::BodySurface& surface) {
  SceneMesh mesh{"body", &surface.mesh, {}, {}};
  for (std::size_t p = 0; p < body::bodyPartCount; ++p)
    mesh.materials.push_back({std::string(body::partName(body::BodyPart(p))), kPartColours[p]});
  mesh.triangleMaterials.reserve(surface.faceParts.size());
  for (body::BodyPart part : surface.faceParts) mesh.triangleMaterials.push_back(std::uint32_t(part));
  return mesh;
}

SceneMesh garmentSceneMesh(const garment::Garment& garment) {
  return {garment.name, &garment.mesh, {{garment.name, garment.colour}}, {}};
}

Result<std::string> bodyToGlb(const body::BodySurface& surface) { return sceneToGlb({{bodySceneMesh(surface)}}); }

}  // namespace scanstation::server
