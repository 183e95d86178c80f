// Layout: 12-byte header, a JSON chunk padded with spaces and a BIN chunk padded with zeros to
// 4 bytes. Per mesh, POSITION and NORMAL share its vertices and each primitive has its own index
// list (unsigned int); the POSITION accessor has min and max, as the specification requires.
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>

#include "scanstation/io/scene_export.hpp"
#include "scene_parts.hpp"

namespace scanstation {
namespace {

constexpr std::uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;     // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;      // "BIN\0"
constexpr int kFloat = 5126, kUnsignedInt = 5125;    // accessor component types
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;

// The BIN chunk being built, with its buffer views and the accessors on them.
class BinaryBuffer {
 public:
  // Appends `values` as a new buffer view (4-byte aligned, as every component here is 4 bytes)
  // and an accessor on it; returns the accessor's index. `extra` adds to the accessor (min, max).
  template <typename T>
  int addAccessor(std::span<const T> values, int target, int componentType, std::size_t count, const char* type,
                  nlohmann::json extra = nlohmann::json::object()) {
    const std::size_t offset = bytes_.size();
    bytes_.resize(offset + values.size_bytes());
    std::memcpy(bytes_.data() + offset, values.data(), values.size_bytes());
    views_.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size_bytes()}, {"target", target}});
    extra.update({{"bufferView", views_.size() - 1}, {"componentType", componentType}, {"count", count}, {"type", type}});
    accessors_.push_back(std::move(extra));
    return int(accessors_.size()) - 1;
  }
  const std::string& bytes() const { return bytes_; }
  const nlohmann::json& views() const { return views_; }
  const nlohmann::json& accessors() const { return accessors_; }

 private:
  std::string bytes_;
  nlohmann::json views_ = nlohmann::json::array();
  nlohmann::json accessors_ = nlohmann::json::array();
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

// The mesh's POSITION (metres) and NORMAL accessors; returns their indices.
std::pair<int, int> addVertices(BinaryBuffer& buffer, const TriangleMesh& mesh) {
  std::vector<float> positions;
  positions.reserve(mesh.vertices.size() * 3);
  std::array<float, 3> min{}, max{};
  min.fill(std::numeric_limits<float>::max());
  max.fill(std::numeric_limits<float>::lowest());
  for (const Eigen::Vector3f& v : mesh.vertices)
    for (int axis = 0; axis < 3; ++axis) {
      // min and max are taken of the very floats written, so that they match them exactly.
      const float metres = v[axis] * scene::kMetresPerMillimetre;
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
  const std::size_t count = mesh.vertices.size();
  const int position = buffer.addAccessor(std::span<const float>(positions), kArrayBuffer, kFloat, count, "VEC3",
                                          {{"min", min}, {"max", max}});
  const int normal = buffer.addAccessor(std::span<const float>(normals), kArrayBuffer, kFloat, count, "VEC3");
  return {position, normal};
}

nlohmann::json materialJson(const std::string& name, const SceneMaterial& material) {
  return {{"name", name},
          {"pbrMetallicRoughness",
           {{"baseColorFactor", material.baseColor}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.9}}}};
}

}  // namespace

Result<std::string> sceneToGlb(const Scene& scene) {
  if (auto ok = scene::check(scene); !ok) return fail(ok.error().context("glb"));
  const scene::Names names = scene::distinctNames(scene);

  BinaryBuffer buffer;
  nlohmann::json meshes = nlohmann::json::array(), nodes = nlohmann::json::array(), materials = nlohmann::json::array();
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    const SceneMesh& sceneMesh = scene.meshes[i];
    const TriangleMesh& mesh = *sceneMesh.mesh;
    const auto [position, normal] = addVertices(buffer, mesh);
    nlohmann::json primitives = nlohmann::json::array();
    for (std::uint32_t m = 0; m < sceneMesh.materials.size(); ++m) {
      std::vector<std::uint32_t> indices;
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        if (scene::materialOf(sceneMesh, t) == m) indices.insert(indices.end(), mesh.triangles[t].begin(), mesh.triangles[t].end());
      if (indices.empty()) continue;  // an accessor may not be empty, and an unused material is left out
      const int index = buffer.addAccessor(std::span<const std::uint32_t>(indices), kElementArrayBuffer, kUnsignedInt,
                                           indices.size(), "SCALAR");
      primitives.push_back({{"attributes", {{"POSITION", position}, {"NORMAL", normal}}},
                            {"indices", index}, {"material", materials.size()}, {"mode", kTriangles}});
      materials.push_back(materialJson(names.materials[i][m], sceneMesh.materials[m]));
    }
    meshes.push_back({{"name", names.meshes[i]}, {"primitives", primitives}});
    nodes.push_back({{"mesh", i}, {"name", names.meshes[i]}});
  }
  nlohmann::json sceneNodes = nlohmann::json::array();
  for (std::size_t i = 0; i < nodes.size(); ++i) sceneNodes.push_back(i);

  const nlohmann::json document = {
      {"asset", {{"version", "2.0"}, {"generator", "scanstation"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", sceneNodes}}}},
      {"nodes", nodes},
      {"meshes", meshes},
      {"materials", materials},
      {"accessors", buffer.accessors()},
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
