#pragma once
// Renders a recording from a body mesh as the rig would capture it.
//
// For every camera pixel a ray is cast into the scene (body + platform). A hit point is lit
// by each projector of the head's schedule group that sees it (shadow ray, inside the
// projector's image, facing it), so projector shadows and interference between heads that
// fire together are real. Each pattern frame is then
//   DN = 255 * gain * (exposure / 8 ms) * albedo * (ambient + sum_p  cos(theta_p) (1 m / d_p)^2 I_p(u_p))
// plus camera noise (read noise and shot noise), clipped at 0 and 255 (saturation) and
// quantised to 8 bits. Albedo is skin by default, low on the top of the head (hair) and,
// optionally, on a band at the hips (dark underwear): real scanners lose points there.
// The noise of each pixel is a hash of (seed, head, frame, pixel), so a seed reproduces a
// recording exactly whatever the number of threads.

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "scanstation/io/recording.hpp"
#include "scanstation/simulators/synth_scene.hpp"

namespace scanstation {

struct SynthOptions {
  std::uint64_t seed = 1;
  double readNoise = 2.0;      // standard deviation in 8-bit levels; 0 renders without any noise
  double levelsPerElectronSqrt = 0.25;  // shot noise: sigma^2 += this^2 * DN (about 16 e- per level)
  double ambient = 0.03;       // booth light, relative to a projector's white at 1 m
  double gain = 1.45;          // skin facing a projector at 1 m under white reads about 210
  double skinAlbedo = 0.55;
  double hairAlbedo = 0.05;    // the top of the head
  double hairDepthMm = 110;    // how far below the crown the hair reaches
  bool darkBand = false;       // dark underwear at the hips
  double darkBandAlbedo = 0.04;
  double platformAlbedo = 0.30;
  std::set<std::string> droppedHeads;  // heads that deliver nothing (and whose projector stays off)
  unsigned threads = 0;                // 0: one per core
};

struct SynthHeadReport {
  std::string headId;
  std::size_t bodyPixels = 0;      // camera pixels whose ray meets the body
  std::size_t litBodyPixels = 0;   // ... that some projector of the group lights
  std::size_t platformPixels = 0;
};

struct SynthReport {
  std::vector<SynthHeadReport> heads;
  std::size_t frames = 0;
};

class ScanSynthesiser {
 public:
  ScanSynthesiser(const SynthScene& scene, SynthOptions options) : scene_(scene), options_(std::move(options)) {}

  // Receives each rendered frame; called from several threads at once.
  using FrameSink = std::function<Status(const RecordingWriter::FrameInfo& info, GrayImage&& image)>;

  // Renders every frame of every head (except dropped ones) into `sink`.
  Result<SynthReport> render(const RigDefinition& rig, const FrameSink& sink) const;
  // ... into `writer`, which must have been created for `rig`.
  Result<SynthReport> render(const RigDefinition& rig, RecordingWriter& writer) const;

 private:
  const SynthScene& scene_;
  SynthOptions options_;
};

}  // namespace scanstation
