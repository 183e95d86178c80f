#include "scanstation/io/mesh_glb.hpp"

#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

namespace scanstation {
namespace {

constexpr std::uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;     // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;      // "BIN\0"
constexpr int kFloat = 5126, kUnsignedInt = 5125;    // accessor component types
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;
constexpr float kMetresPerMillimetre = 0.001f;

// The BIN chunk being built, and the buffer views that describe its parts.
class BinaryBuffer {
 public:
  // Appends `values` as a new buffer view (4-byte aligned, as every component here is 4 bytes).
  template <typename T>
  int addView(std::span<const T> values, int target) {
    const std::size_t offset = bytes_.size();
    bytes_.resize(offset + values.size_bytes());
    std::memcpy(bytes_.data() + offset, values.data(), values.size_bytes());
    views_.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size_bytes()}, {"target", target}});
    return int(views_.size()) - 1;
  }
  const std::string& bytes() const { return bytes_; }
  const nlohmann::json& views() const { return views_; }

 private:
  std::string bytes_;
  nlohmann::json views_ = nlohmann::json::array();
};

void appendWord(std::string& out, std::uint32_t word) {
  char bytes[4];
  std::memcpy(bytes, &word, 4);  // glb is little-endian, as is every machine this runs on
  out.append(bytes, 4);
}

void appendChunk(std::string& out, std::uint32_t type, std::string payload, char padding) {
  payload.resize((payload.size() + 3) / 4 * 4, padding);
  appendWord(out, std::uint32_t(payload.size()));
  appendWord(out, type);
  out += payload;
}

Status validateScene(const GlbScene& scene) {
  if (scene.mesh == nullptr || scene.mesh->empty()) return fail(ErrorCode::InvalidInput, "glb: the mesh has no triangles");
  if (auto ok = scene.mesh->validate(); !ok) return fail(ok.error().context("glb"));
  if (scene.triangleMaterials.size() != scene.mesh->triangles.size())
    return fail(ErrorCode::InvalidInput, "glb: " + std::to_string(scene.triangleMaterials.size()) + " material indices for " +
                                             std::to_string(scene.mesh->triangles.size()) + " triangles");
  for (std::size_t t = 0; t < scene.triangleMaterials.size(); ++t)
    if (scene.triangleMaterials[t] >= scene.materials.size())
      return fail(ErrorCode::InvalidInput, "glb: triangle " + std::to_string(t) + " has material " +
                                               std::to_string(scene.triangleMaterials[t]) + " of " +
                                               std::to_string(scene.materials.size()));
  return {};
}

}  // namespace

Result<std::string> meshToGlb(const GlbScene& scene) {
  if (auto ok = validateScene(scene); !ok) return fail(ok.error());
  const TriangleMesh& mesh = *scene.mesh;

  std::vector<float> positions;
  positions.reserve(mesh.vertices.size() * 3);
  std::array<float, 3> min{}, max{};
  min.fill(std::numeric_limits<float>::max());
  max.fill(std::numeric_limits<float>::lowest());
  for (const Eigen::Vector3f& v : mesh.vertices)
    for (int axis = 0; axis < 3; ++axis) {
      // min and max are taken of the very floats written, so that they match them exactly.
      const float metres = v[axis] * kMetresPerMillimetre;
      positions.push_back(metres);
      min[axis] = std::min(min[axis], metres);
      max[axis] = std::max(max[axis], metres);
    }
  std::vector<float> normals;
  normals.reserve(mesh.vertices.size() * 3);
  for (Eigen::Vector3f n : mesh.vertexNormals()) {
    // glTF requires unit normals; a vertex on no triangle has none, and gets "up".
    if (n.squaredNorm() < 0.5f) n = Eigen::Vector3f::UnitY();
    normals.insert(normals.end(), {n.x(), n.y(), n.z()});
  }

  BinaryBuffer buffer;
  nlohmann::json accessors = nlohmann::json::array();
  const std::size_t vertexCount = mesh.vertices.size();
  accessors.push_back({{"bufferView", buffer.addView(std::span<const float>(positions), kArrayBuffer)},
                       {"componentType", kFloat}, {"count", vertexCount}, {"type", "VEC3"}, {"min", min}, {"max", max}});
  accessors.push_back({{"bufferView", buffer.addView(std::span<const float>(normals), kArrayBuffer)},
                       {"componentType", kFloat}, {"count", vertexCount}, {"type", "VEC3"}});

  nlohmann::json primitives = nlohmann::json::array();
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    std::vector<std::uint32_t> indices;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      if (scene.triangleMaterials[t] == m) indices.insert(indices.end(), mesh.triangles[t].begin(), mesh.triangles[t].end());
    if (indices.empty()) continue;  // an accessor may not be empty
    accessors.push_back({{"bufferView", buffer.addView(std::span<const std::uint32_t>(indices), kElementArrayBuffer)},
                         {"componentType", kUnsignedInt}, {"count", indices.size()}, {"type", "SCALAR"}});
    primitives.push_back({{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                          {"indices", accessors.size() - 1}, {"material", m}, {"mode", kTriangles}});
  }
  nlohmann::json materials = nlohmann::json::array();
  for (const GlbMaterial& material : scene.materials)
    materials.push_back({{"name", material.name},
                         {"pbrMetallicRoughness", {{"baseColorFactor", material.baseColor}, {"metallicFactor", 0.0},
                                                   {"roughnessFactor", 0.9}}}});

  const nlohmann::json document = {
      {"asset", {{"version", "2.0"}, {"generator", "scanstation"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}, {"name", scene.name}}}},
      {"meshes", {{{"name", scene.name}, {"primitives", primitives}}}},
      {"materials", materials},
      {"accessors", accessors},
      {"bufferViews", buffer.views()},
      {"buffers", {{{"byteLength", buffer.bytes().size()}}}},
  };

  std::string chunks;
  appendChunk(chunks, kJsonChunk, document.dump(), ' ');
  appendChunk(chunks, kBinChunk, buffer.bytes(), '\0');
  std::string glb;
  appendWord(glb, kGlbMagic);
  appendWord(glb, 2);
  appendWord(glb, std::uint32_t(12 + chunks.size()));
  return glb + chunks;
}

}  // namespace scanstation
