#include "scanstation/scan/decode.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace scanstation {
namespace {

// The finest Gray bits blur at their many stripe edges in a real camera; the phase corrects
// them, so only the coarser bits must be clear-cut.
constexpr int kFineBits = 2;

}  // namespace

Result<ProjectorCodes> decodeHead(const RigDefinition& rig, const Head& head, std::span<const GrayImage> frames,
                                  const DecodeOptions& options) {
  ProjectorCodes codes;
  if (auto ok = decodeHeadInto(rig, head, frames, options, codes); !ok) return fail(ok.error());
  return codes;
}

Status decodeHeadInto(const RigDefinition& rig, const Head& head, std::span<const GrayImage> frames,
                      const DecodeOptions& options, ProjectorCodes& codes) {
  const PatternSet& patterns = rig.patterns;
  if (frames.size() != std::size_t(patterns.frameCount()))
    return fail(ErrorCode::InvalidInput, "head " + head.id + ": " + std::to_string(frames.size()) + " frames, the pattern set has " +
                                             std::to_string(patterns.frameCount()));
  const int width = head.camera.model.width, height = head.camera.model.height;
  const std::size_t n = std::size_t(width) * height;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (frames[f].width != width || frames[f].height != height || frames[f].pixels.size() != n)
      return fail(ErrorCode::InvalidInput, "head " + head.id + ": frame " + std::to_string(f) + " is " +
                                               std::to_string(frames[f].width) + "x" + std::to_string(frames[f].height) +
                                               ", the camera is " + std::to_string(width) + "x" + std::to_string(height));
  }
  const std::uint8_t* white = frames[0].pixels.data();
  const std::uint8_t* black = frames[1].pixels.data();
  const int bits = patterns.grayBits;
  const int steps = patterns.phaseSteps;
  const double projectorWidth = head.projector.model.width;
  const float stripeWidth = float(projectorWidth / double(1 << bits));
  const float period = float(patterns.phasePeriodPx);

  std::vector<float> cosines(steps), sines(steps);
  for (int k = 0; k < steps; ++k) {
    cosines[k] = float(std::cos(2 * std::numbers::pi * k / steps));
    sines[k] = float(std::sin(2 * std::numbers::pi * k / steps));
  }

  codes.valid = 0;
  codes.width = width;
  codes.height = height;
  codes.column.assign(n, std::numeric_limits<float>::quiet_NaN());
  codes.confidence.assign(n, 0.f);

  // Row by row, frame-major inside a row: each pass is a tight loop over contiguous bytes.
  std::vector<std::uint16_t> gray(width);
  std::vector<std::uint8_t> weakest(width);  // smallest |on - off| over the coarse bits
  std::vector<float> s(width), c(width);
  for (int y = 0; y < height; ++y) {
    const std::size_t row = std::size_t(y) * width;
    std::fill(gray.begin(), gray.end(), 0);
    std::fill(weakest.begin(), weakest.end(), 255);
    for (int b = 0; b < bits; ++b) {
      const std::uint8_t* on = frames[2 + 2 * b].pixels.data() + row;
      const std::uint8_t* off = frames[3 + 2 * b].pixels.data() + row;
      for (int x = 0; x < width; ++x) gray[x] = std::uint16_t((gray[x] << 1) | (on[x] > off[x] ? 1 : 0));
      if (b < bits - kFineBits) {
        for (int x = 0; x < width; ++x)
          weakest[x] = std::min(weakest[x], std::uint8_t(std::abs(int(on[x]) - int(off[x]))));
      }
    }
    std::fill(s.begin(), s.end(), 0.f);
    std::fill(c.begin(), c.end(), 0.f);
    for (int k = 0; k < steps; ++k) {
      const std::uint8_t* p = frames[2 + 2 * bits + k].pixels.data() + row;
      for (int x = 0; x < width; ++x) {
        s[x] += float(p[x]) * sines[k];
        c[x] += float(p[x]) * cosines[k];
      }
    }
    for (int x = 0; x < width; ++x) {
      const std::size_t i = row + x;
      if (int(white[i]) - int(black[i]) < options.minContrast || white[i] >= options.saturationLevel) continue;
      const float contrast = float(int(white[i]) - int(black[i]));
      // A coarse bit whose frame and inverse barely differ was lit by two projectors (or is
      // a mixed pixel): its stripe cannot be trusted.
      if (float(weakest[x]) < options.minBitContrastRatio * contrast) continue;
      const float modulation = 2.f / float(steps) * std::sqrt(s[x] * s[x] + c[x] * c[x]);
      // One projector's sinusoid has half the white-black contrast as its amplitude; light of
      // a second projector (interference) or a mixed pixel lowers that ratio.
      if (modulation < options.minPhaseModulation || modulation < options.minModulationRatio * contrast) continue;
      unsigned stripe = gray[x];
      for (unsigned shift = 1; shift < unsigned(bits); shift <<= 1) stripe ^= stripe >> shift;
      const float coarse = (float(stripe) + 0.5f) * stripeWidth - 0.5f;
      float phase = std::atan2(-s[x], c[x]);
      if (phase < 0) phase += float(2 * std::numbers::pi);
      const float fine = phase / float(2 * std::numbers::pi) * period;
      const float column = fine + std::round((coarse - fine) / period) * period;
      // The Gray stripe and the phase must agree to within about a stripe: more means a
      // wrong Gray word (a flipped high bit), not a boundary error.
      if (std::abs(column - coarse) > options.maxCodeDisagreement * stripeWidth) continue;
      if (column < -0.5f || column > float(projectorWidth) - 0.5f) continue;
      codes.column[i] = column;
      codes.confidence[i] = std::min(1.f, modulation / options.referenceModulation);
      ++codes.valid;
    }
  }
  return {};
}

}  // namespace scanstation
