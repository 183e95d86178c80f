#pragma once
// The zero level set of a scalar field sampled on a regular grid, as closed oriented contours
// (marching squares). Negative is inside: contours run counter-clockwise around it.

#include <cstdint>
#include <vector>

#include "scanstation/body/section.hpp"

namespace scanstation::body {

struct ScalarGrid {
  int width = 0, height = 0;
  float cell = 1;
  Point2 origin{0, 0};  // position of node (0, 0)
  std::vector<float> value;
  std::vector<std::uint8_t> known;  // 0: no data reached the node; its value is a guess

  void reset(int w, int h, float cellSize, const Point2& at);
  std::size_t index(int i, int j) const { return std::size_t(j) * std::size_t(width) + std::size_t(i); }
  Point2 node(int i, int j) const { return origin + cell * Point2(float(i), float(j)); }
};

// Traces the zero crossings through squares whose four nodes are known. Where data is missing
// the crossings stop; each chain that stops is joined to the chain whose start best continues it
// (near, and in the direction it was heading) by a cubic Hermite bridge of at most `maxBridge`,
// whose points are flagged as bridged. Loops whose area is below minArea, holes (clockwise loops)
// and chains left open are dropped.
std::vector<Contour> traceZeroContours(const ScalarGrid& grid, float minArea, float maxBridge);

}  // namespace scanstation::body
