#pragma once
// Cross-sections: a plane through the body and the closed contours where the body's surface
// meets it. Contours are 2D polygons in the plane's own (u, v) frame, counter-clockwise (positive
// area) seen from the tip of the plane's normal, so the body's inside is on their left.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace scanstation::body {

using Point2 = Eigen::Vector2f;

struct SectionPlane {
  Eigen::Vector3f origin{0, 0, 0};
  Eigen::Vector3f normal{0, 1, 0};  // unit
  Eigen::Vector3f u{0, 0, 1};       // unit, in the plane; u x v = normal
  Eigen::Vector3f v{1, 0, 0};

  // The horizontal plane at height y: (u, v) = (z, x), normal +Y.
  static SectionPlane horizontal(float y);
  // Any plane: u and v are chosen (deterministically) for the given normal.
  static SectionPlane through(const Eigen::Vector3f& origin, const Eigen::Vector3f& normal);

  Point2 project(const Eigen::Vector3f& p) const;
  Eigen::Vector3f toWorld(const Point2& q) const;
  float height(const Eigen::Vector3f& p) const { return normal.dot(p - origin); }
};

struct Contour {
  std::vector<Point2> points;          // closed: the last point joins the first
  std::vector<std::uint8_t> bridged;   // per point: 1 where no data was near and a gap was bridged

  std::size_t size() const { return points.size(); }
  bool anyBridged() const;
  float bridgedFraction() const;
};

// Drops points within `epsilon` of the point before them (a section through a mesh vertex
// crosses several edges at that vertex), keeping the bridged flags in step.
void removeRepeatedPoints(Contour& contour, float epsilon = 1e-3f);

// Makes a contour a simple polygon where its bridged stretches cross it (a bridge across a gap
// that cuts back over the data, or two bridges crossing): at each crossing the loop is cut in two
// and the larger counter-clockwise part kept. Unbridged stretches, traced from a field, never
// cross each other, so only segments touching a bridged point are tested.
void removeSelfCrossings(Contour& contour);

// Polygon geometry on a contour's points.
float signedArea(const std::vector<Point2>& polygon);
float perimeter(const std::vector<Point2>& polygon);
Point2 areaCentroid(const std::vector<Point2>& polygon);
std::vector<Point2> convexHull(std::vector<Point2> points);  // counter-clockwise, no repeats
// The length a tape laid around the section would read.
float tapeLength(const std::vector<Point2>& polygon);
bool contains(const std::vector<Point2>& polygon, const Point2& q);
float distanceToPolygon(const std::vector<Point2>& polygon, const Point2& q);

struct Box2 {
  Point2 min{0, 0}, max{0, 0};
  bool overlaps(const Box2& other, float margin = 0) const;
};
Box2 bounds(const std::vector<Point2>& polygon);

}  // namespace scanstation::body
