#include "scanstation/body/surface_sections.hpp"

#include "scanstation/common/parallel.hpp"

namespace scanstation::body {

std::vector<std::vector<Contour>> SurfaceSections::horizontalSections(const std::vector<float>& heights,
                                                                      unsigned threads) const {
  std::vector<std::vector<Contour>> sections(heights.size());
  (void)parallelFor(heights.size(), threads, [&](std::size_t k) -> Status {
    sections[k] = section(SectionPlane::horizontal(heights[k]));
    return {};
  });
  return sections;
}

}  // namespace scanstation::body
