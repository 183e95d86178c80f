#pragma once
// A garment fitted on a body, the whole way: the pattern, its mesh refined (thesis 6.6: HC
// smoothing with the openings' edges fixed, then Loop subdivision that keeps them in place, as
// many levels as the garment's density), and kept outside the body -- and outside the garment
// worn under it, if any (6.8). A library pattern or a sketched outline gives the coarse garment.

#include <optional>

#include "scanstation/garment/pattern.hpp"
#include "scanstation/garment/penetration.hpp"

namespace scanstation::garment {

struct FitOptions {
  float sigmaMm = 2;     // how far outside the layer beneath every garment vertex ends
  int smoothingIterations = 5;
  unsigned threads = 0;  // 0: one per core
};

struct FitTimes {
  double patternMs = 0, refineMs = 0, penetrationMs = 0, totalMs = 0;
};

struct FittedGarment {
  Garment garment;
  FitTimes times;
  PenetrationReport body;                  // against the body
  std::optional<PenetrationReport> under;  // against the garment beneath
};

Result<FittedGarment> fitGarment(const DressForm& form, const GarmentSpec& spec, const Parameters& parameters, const Garment* under = nullptr,
                                 const FitOptions& options = {});

// A sketched garment the same way, from its outline; `density` levels of subdivision (0 to 3).
Result<FittedGarment> fitSketch(const DressForm& form, const SketchOutline& outline, int density = 2, const Garment* under = nullptr,
                                const FitOptions& options = {});

// The refinement and penetration passes on a coarse garment, whose covered body vertices are given.
Result<FittedGarment> finishGarment(const DressForm& form, Garment coarse, std::vector<std::uint8_t> covered, int density, const Garment* under,
                                    const FitOptions& options);

}  // namespace scanstation::garment
