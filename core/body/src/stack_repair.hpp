#pragma once
// Repairs of a scan's section stack where the data is missing over a height rather than round a
// section: a band of dark clothing (no section at all over some centimetres), a slice or two lost
// on a hand, and dark hair (the head's sections stop short of the crown).

#include "scanstation/body/slice_stack.hpp"

namespace scanstation::body {

// Where a contour starts (nothing below it) and, at most `maxGapSlices` below, contours lie under
// it with nothing above them, the sections in between are filled by blending the signed distance
// fields of the two sides (so two legs below and one pelvis above blend with the change of
// topology where the fields say). Every filled point is flagged as bridged.
void fillVerticalGaps(SliceStack& stack, std::size_t maxGapSlices);

// A limb whose top stops a slice or few short of where it joins the body (the sections where it
// meets the torso were mostly guessed and dropped) is carried up, as copies of its top, to the
// section that covers it, so it merges there rather than being closed on its own.
void joinEndsBelowMerges(SliceStack& stack, std::size_t maxGapSlices);

// A top whose section is still wide (the data stopped, as on dark hair; a surface closing over
// would have shrunk to a point) -- with nothing above it, or only scraps a tenth its size, which
// are dropped -- is closed by a half spheroid on that section: scaled copies of it up to 1.05
// times its equivalent radius above it, the skull's shape above its widest section. Returns the
// highest such dome's top (or -infinity if none was added).
float extendOpenTops(SliceStack& stack, float minOpenRadiusMm = 30);

// Links slices k and k + 1 from their contours' overlaps.
void relinkSlices(SliceStack& stack, std::size_t k);
// Removes the contours marked in `drop` (per slice, per contour) and relinks the stack.
void eraseContours(SliceStack& stack, const std::vector<std::vector<std::uint8_t>>& drop);

}  // namespace scanstation::body
