#include "scanstation/rig/patterns.hpp"

#include <cmath>
#include <numbers>

namespace scanstation {

std::string PatternFrame::name() const {
  switch (kind) {
    case PatternKind::White: return "white";
    case PatternKind::Black: return "black";
    case PatternKind::Gray: return "gray" + std::to_string(index);
    case PatternKind::GrayInverse: return "gray" + std::to_string(index) + "-inv";
    case PatternKind::Phase: return "phase" + std::to_string(index);
  }
  return "unknown";
}

int grayCode(int value) { return value ^ (value >> 1); }

std::vector<PatternFrame> PatternSet::frames() const {
  std::vector<PatternFrame> out;
  out.reserve(static_cast<std::size_t>(frameCount()));
  out.push_back({PatternKind::White, 0});
  out.push_back({PatternKind::Black, 0});
  for (int bit = 0; bit < grayBits; ++bit) {
    out.push_back({PatternKind::Gray, bit});
    out.push_back({PatternKind::GrayInverse, bit});
  }
  for (int step = 0; step < phaseSteps; ++step) out.push_back({PatternKind::Phase, step});
  return out;
}

double PatternSet::intensity(const PatternFrame& frame, double u, int projectorWidth) const {
  switch (frame.kind) {
    case PatternKind::White: return 1.0;
    case PatternKind::Black: return 0.0;
    case PatternKind::Gray:
    case PatternKind::GrayInverse: {
      const int stripe = static_cast<int>(std::floor((u + 0.5) * (1 << grayBits) / projectorWidth));
      const bool on = (grayCode(stripe) >> (grayBits - 1 - frame.index)) & 1;
      return (on != (frame.kind == PatternKind::GrayInverse)) ? 1.0 : 0.0;
    }
    case PatternKind::Phase: {
      const double phase = 2 * std::numbers::pi * (u / phasePeriodPx + double(frame.index) / phaseSteps);
      return 0.5 + 0.5 * std::cos(phase);
    }
  }
  return 0.0;
}

}  // namespace scanstation
