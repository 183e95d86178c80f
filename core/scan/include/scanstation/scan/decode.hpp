#pragma once
// Structured-light decoding of one head's frames (the pattern set of patterns.hpp) into the
// projector column that lit each camera pixel, with sub-pixel precision and a confidence.
//
//  1. Validity from the reference frames: white - black must show enough modulation, and
//     white must not be saturated.
//  2. Gray code: bit i is set where frame gray_i is brighter than its inverse; the Gray word
//     gives the stripe, whose centre is the coarse column u_g.
//  3. Phase: phi = atan2(-sum I_k sin d_k, sum I_k cos d_k) gives the column modulo the period
//     P; the period index is the one that puts the column nearest u_g. Because the stripes are
//     narrower than P/3, a Gray word off by one stripe at a boundary (the classic unwrapping
//     spike) still picks the right period, so those errors are corrected, not left as spikes.
//     The phase modulation B = (2/N) |sum I_k e^{i d_k}| must pass a threshold too.
//  4. Checks that reject interference (two projectors on one spot) and wrong codes: B and
//     the coarse Gray bits' |frame - inverse| must be a good share of the white-black
//     contrast, and the phase column must agree with the Gray stripe.
//  5. Confidence = min(1, B / referenceModulation).

#include <span>
#include <vector>

#include "scanstation/common/error.hpp"
#include "scanstation/common/gray_image.hpp"
#include "scanstation/rig/rig_definition.hpp"

namespace scanstation {

struct DecodeOptions {
  int minContrast = 12;            // white - black, in 8-bit levels
  int saturationLevel = 250;       // a white frame at or above this is saturated
  float minPhaseModulation = 6;    // B, in 8-bit levels
  float minModulationRatio = 0.4f;  // B / (white - black); a single projector gives 0.5
  float minBitContrastRatio = 0.25f; // |gray - inverse| / (white - black) for all but the 2 finest bits
  float maxCodeDisagreement = 1.0f;  // |phase column - Gray stripe centre|, in stripes
  float referenceModulation = 60;  // B that earns confidence 1
};

struct ProjectorCodes {
  int width = 0;
  int height = 0;
  std::vector<float> column;      // projector column per pixel; NaN where invalid
  std::vector<float> confidence;  // 0 where invalid
  std::size_t valid = 0;
};

// `frames` in the rig's pattern order. Fails on a wrong frame count or size.
Result<ProjectorCodes> decodeHead(const RigDefinition& rig, const Head& head, std::span<const GrayImage> frames,
                                  const DecodeOptions& options = {});
// The same into `out`, reusing its memory: a station decodes every scan into the same
// buffers, since fresh pages cost more than the decoding itself.
Status decodeHeadInto(const RigDefinition& rig, const Head& head, std::span<const GrayImage> frames,
                      const DecodeOptions& options, ProjectorCodes& out);

}  // namespace scanstation
