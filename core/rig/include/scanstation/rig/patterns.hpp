#pragma once
// The structured-light pattern set every head projects, in this order:
//   white, black                      reference frames (full on, full off)
//   gray0, gray0-inv ... grayB-1(-inv) Gray code of projector columns, most significant bit first,
//                                     each followed by its inverse for robust thresholding
//   phase0 ... phaseN-1               N-step phase shift: I_k(u) = 1/2 + 1/2 cos(2 pi u / P + 2 pi k / N)
// where u is the continuous projector column (pixel centres at integers) and P the period in
// projector pixels. The Gray code word of column u is floor((u + 1/2) 2^B / W), so B bits
// split a W-pixel-wide projector into 2^B stripes; the phase refines the position inside one.

#include <string>
#include <vector>

namespace scanstation {

enum class PatternKind { White, Black, Gray, GrayInverse, Phase };

struct PatternFrame {
  PatternKind kind = PatternKind::White;
  int index = 0;  // the Gray code bit (0 = most significant) or the phase step

  std::string name() const;  // "white", "gray3-inv", "phase1", ...
  bool operator==(const PatternFrame&) const = default;
};

struct PatternSet {
  int grayBits = 8;
  int phaseSteps = 4;
  double phasePeriodPx = 16;

  std::vector<PatternFrame> frames() const;
  int frameCount() const { return 2 + 2 * grayBits + phaseSteps; }
  // Relative projector intensity in [0, 1] of a frame at projector column u.
  double intensity(const PatternFrame& frame, double u, int projectorWidth) const;
};

int grayCode(int value);

}  // namespace scanstation
