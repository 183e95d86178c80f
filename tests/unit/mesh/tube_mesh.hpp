#pragma once
// An open cylinder tube the size of a garment's sleeve, and its mid-height girth: what the
// refinement tests and benchmark smooth and subdivide. Header-only so that the benchmark uses the
// same shape as the tests.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "scanstation/mesh/triangle_mesh.hpp"

namespace scanstation::test {

struct TubeShape {
  float radiusMm = 150;
  float heightMm = 400;
  std::uint32_t around = 96;  // segments around
  std::uint32_t rings = 40;   // segments up: rings + 1 rows of vertices, the first and last the boundaries
  float radialNoiseMm = 0;    // standard deviation, on the rows between the boundaries
  std::uint32_t seed = 1;
};

// Axis +Y from Y = 0, triangles facing outwards; vertex (i, row) is row * around + i.
inline TriangleMesh openTube(const TubeShape& shape) {
  std::mt19937 random(shape.seed);
  std::normal_distribution<float> noise(0.0f, shape.radialNoiseMm);
  TriangleMesh mesh;
  for (std::uint32_t row = 0; row <= shape.rings; ++row) {
    const bool boundary = row == 0 || row == shape.rings;
    for (std::uint32_t i = 0; i < shape.around; ++i) {
      const float angle = 2 * std::numbers::pi_v<float> * float(i) / float(shape.around);
      const float r = shape.radiusMm + (boundary || shape.radialNoiseMm == 0 ? 0.0f : noise(random));
      mesh.vertices.emplace_back(r * std::cos(angle), shape.heightMm * float(row) / float(shape.rings),
                                 r * std::sin(angle));
    }
  }
  const auto at = [&](std::uint32_t i, std::uint32_t row) { return row * shape.around + i % shape.around; };
  for (std::uint32_t row = 0; row < shape.rings; ++row) {
    for (std::uint32_t i = 0; i < shape.around; ++i) {
      mesh.triangles.push_back({at(i, row), at(i, row + 1), at(i + 1, row + 1)});
      mesh.triangles.push_back({at(i, row), at(i + 1, row + 1), at(i + 1, row)});
    }
  }
  return mesh;
}

// Perimeter of the mesh's section by the plane Y = y: what a tape laid around a sleeve there
// would read on a convex section. `y` must not be a vertex's height.
inline double girthAt(const TriangleMesh& mesh, float y) {
  double perimeter = 0;
  for (const auto& t : mesh.triangles) {
    Eigen::Vector3f crossings[2];
    int found = 0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& a = mesh.vertices[t[k]];
      const Eigen::Vector3f& b = mesh.vertices[t[(k + 1) % 3]];
      if ((a.y() > y) != (b.y() > y) && found < 2) crossings[found++] = a + (b - a) * ((y - a.y()) / (b.y() - a.y()));
    }
    if (found == 2) perimeter += (crossings[1] - crossings[0]).norm();
  }
  return perimeter;
}

}  // namespace scanstation::test
