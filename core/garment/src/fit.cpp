#include "scanstation/garment/fit.hpp"

#include <chrono>
#include <fmt/format.h>

#include "scanstation/garment/sketch_garment.hpp"
#include "scanstation/mesh/loop_subdivision.hpp"
#include "scanstation/mesh/mesh_smoothing.hpp"

namespace scanstation::garment {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

Status refine(Garment& garment, int smoothingIterations, int levels) {
  SmoothingOptions smoothing;
  smoothing.iterations = smoothingIterations;
  smoothing.fixed.assign(garment.hanging.begin(), garment.hanging.end());
  if (auto smoothed = smoothMesh(garment.mesh, smoothing); !smoothed) return fail(smoothed.error());
  auto fine = loopSubdivide(garment.mesh, levels, LoopBoundaryRule::Midpoint, garment.hanging);
  if (!fine) return fail(fine.error());
  garment.hanging.resize(fine->mesh.vertices.size(), 0);  // the input's vertices keep their indices
  std::vector<body::BodyPart> parts;
  parts.reserve(fine->faceOrigin.size());
  for (std::uint32_t origin : fine->faceOrigin) parts.push_back(garment.faceParts[origin]);
  garment.mesh = std::move(fine->mesh);
  garment.faceParts = std::move(parts);
  return {};
}

}  // namespace

Result<FittedGarment> finishGarment(const DressForm& form, Garment coarse, std::vector<std::uint8_t> covered, int density, const Garment* under,
                                    const FitOptions& options) {
  FittedGarment out;
  out.garment = std::move(coarse);
  auto step = Clock::now();
  if (Status s = refine(out.garment, options.smoothingIterations, density); !s) return fail(s.error());
  out.times.refineMs = msSince(step);

  step = Clock::now();
  const Layer bodyLayer{&form.surface().mesh, &form.distance(), std::move(covered)};
  auto body = resolvePenetration(out.garment.mesh, bodyLayer, options.sigmaMm, options.threads);
  if (!body) return fail(body.error());
  out.body = *body;
  if (under) {
    auto underDistance = MeshDistanceQuery::create(under->mesh);
    if (!underDistance) return fail(underDistance.error());
    auto layered = resolvePenetration(out.garment.mesh, Layer{&under->mesh, &*underDistance, {}}, options.sigmaMm, options.threads);
    if (!layered) return fail(layered.error());
    out.under = *layered;
  }
  out.times.penetrationMs = msSince(step);
  return out;
}

Result<FittedGarment> fitGarment(const DressForm& form, const GarmentSpec& spec, const Parameters& parameters, const Garment* under,
                                 const FitOptions& options) {
  const auto start = Clock::now();
  auto pattern = makePattern(form, spec, parameters);
  if (!pattern) return fail(pattern.error());
  const double patternMs = msSince(start);
  auto out = finishGarment(form, std::move(*pattern), coveredVertices(form, spec, parameters), int(parameters.at("density")), under, options);
  if (!out) return out;
  out->times.patternMs = patternMs;
  out->times.totalMs = msSince(start);
  return out;
}

Result<FittedGarment> fitSketch(const DressForm& form, const SketchOutline& outline, int density, const Garment* under, const FitOptions& options) {
  if (density < 0 || density > 3) return fail(ErrorCode::InvalidInput, fmt::format("density {} is out of range: 0 to 3 levels of subdivision", density));
  const auto start = Clock::now();
  auto coarse = makeSketchGarment(form, outline);
  if (!coarse) return fail(coarse.error());
  const double patternMs = msSince(start);
  coarse->garment.parameters["density"] = float(density);
  auto out = finishGarment(form, std::move(coarse->garment), std::move(coarse->covered), density, under, options);
  if (!out) return out;
  out->times.patternMs = patternMs;
  out->times.totalMs = msSince(start);
  return out;
}

}  // namespace scanstation::garment
