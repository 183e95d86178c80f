#include "scanstation/garment/fit.hpp"

#include <chrono>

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

Result<FittedGarment> fitGarment(const DressForm& form, const GarmentSpec& spec, const Parameters& parameters, const Garment* under,
                                 const FitOptions& options) {
  FittedGarment out;
  const auto start = Clock::now();
  auto pattern = makePattern(form, spec, parameters);
  if (!pattern) return fail(pattern.error());
  out.garment = std::move(*pattern);
  out.times.patternMs = msSince(start);

  auto step = Clock::now();
  if (Status s = refine(out.garment, options.smoothingIterations, int(parameters.at("density"))); !s) return fail(s.error());
  out.times.refineMs = msSince(step);

  step = Clock::now();
  const Layer bodyLayer{&form.surface().mesh, &form.distance(), coveredVertices(form, spec, parameters)};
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
  out.times.totalMs = msSince(start);
  return out;
}

}  // namespace scanstation::garment
