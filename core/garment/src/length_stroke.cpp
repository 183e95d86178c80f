#include "scanstation/garment/length_stroke.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <string>

namespace scanstation::garment {

namespace {

constexpr float maxSlope = 0.5f;  // of the stroke's rise over its run: steeper is not a level line

}  // namespace

Result<float> strokeHeight(const std::vector<body::Point2>& stroke, const DressForm& form, const std::vector<body::BodyPart>& parts) {
  if (stroke.size() < 2) return fail(ErrorCode::InvalidInput, "a length stroke needs at least two points");
  float xMin = 1e30f, xMax = -1e30f, yMin = 1e30f, yMax = -1e30f, ySum = 0;
  for (const body::Point2& p : stroke) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return fail(ErrorCode::InvalidInput, "a length stroke's point is not a finite number");
    xMin = std::min(xMin, p.x());
    xMax = std::max(xMax, p.x());
    yMin = std::min(yMin, p.y());
    yMax = std::max(yMax, p.y());
    ySum += p.y();
  }
  if (xMax - xMin <= 0 || yMax - yMin > maxSlope * (xMax - xMin))
    return fail(ErrorCode::InvalidInput, fmt::format("the length stroke is not level: it rises {:.0f} mm over {:.0f} mm across", yMax - yMin, xMax - xMin));
  const float y = ySum / float(stroke.size());
  // Across the body: its span overlaps a section of the body at that height (world X is the
  // section's second coordinate).
  for (const PartContour& c : form.sectionAt(y)) {
    const body::Box2 box = body::bounds(c.contour.points);
    if (std::ranges::find(parts, c.part) != parts.end() && xMax >= box.min.y() && xMin <= box.max.y()) return y;
  }
  std::string names;
  for (body::BodyPart p : parts) names += (names.empty() ? "" : " or ") + std::string(body::partName(p));
  return fail(ErrorCode::InvalidInput,
              fmt::format("the length stroke at height {:.0f} mm (x {:.0f} to {:.0f} mm) misses the body's {}", y, xMin, xMax, names));
}

}  // namespace scanstation::garment
