#include "scanstation/mesh/triangle_mesh.hpp"

#include <string>

namespace scanstation {

AxisAlignedBox TriangleMesh::bounds() const {
  AxisAlignedBox box;
  if (vertices.empty()) return box;
  box.min = box.max = vertices.front();
  for (const auto& v : vertices) {
    box.min = box.min.cwiseMin(v);
    box.max = box.max.cwiseMax(v);
  }
  return box;
}

std::vector<Eigen::Vector3f> TriangleMesh::vertexNormals() const {
  std::vector<Eigen::Vector3f> normals(vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& t : triangles) {
    // The cross product's length is twice the area: that is the weighting.
    const Eigen::Vector3f n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    for (auto i : t) normals[i] += n;
  }
  for (auto& n : normals) {
    const float length = n.norm();
    if (length > 0) n /= length;
  }
  return normals;
}

Status TriangleMesh::validate() const {
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite())
      return fail(ErrorCode::InvalidInput, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (auto index : triangles[i]) {
      if (index >= vertices.size())
        return fail(ErrorCode::InvalidInput, "triangle " + std::to_string(i) + " refers to vertex " +
                                                 std::to_string(index) + " of " + std::to_string(vertices.size()));
    }
  }
  return {};
}

}  // namespace scanstation
