#pragma once
// A length set by a horizontal stroke on the body (thesis 4.2): a polyline in the front view, in
// body millimetres (x to the viewer's right, which is the subject's left, +X; y up), whose height
// becomes a garment's edge. A stroke that is not level, or that passes beside the body rather
// than across the part whose edge it sets, is refused with what was wrong.

#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/garment/dress_form.hpp"

namespace scanstation::garment {

// The stroke's height: the mean of its points' heights. It must cross a section of one of the
// `parts` there (a hem, the torso; a sleeve's end, an arm).
Result<float> strokeHeight(const std::vector<body::Point2>& stroke, const DressForm& form, const std::vector<body::BodyPart>& parts);

}  // namespace scanstation::garment
