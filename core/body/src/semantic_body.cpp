#include "scanstation/body/semantic_body.hpp"

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>

#include "scanstation/body/body_files.hpp"
#include "scanstation/common/files.hpp"

namespace scanstation::body {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

nlohmann::json point(const Eigen::Vector3f& p) {
  auto round = [](float v) { return std::round(double(v) * 10) / 10; };
  return nlohmann::json::array({round(p.x()), round(p.y()), round(p.z())});
}
double rounded(float v) { return std::round(double(v) * 10) / 10; }

nlohmann::json lodToJson(const LevelOfDetail& lod) {
  nlohmann::json parts = nlohmann::json::object();
  for (std::size_t p = 0; p < bodyPartCount; ++p)
    parts[std::string(partName(BodyPart(p)))] = {{"sector_degrees", lod.parts[p].sectorDegrees}, {"tolerance", lod.parts[p].tolerance}};
  return {{"slice_spacing_mm", lod.sliceSpacingMm}, {"max_deviation_mm", lod.maxDeviationMm}, {"parts", parts}};
}

}  // namespace

Result<SemanticBody> buildSemanticBody(const SurfaceSections& surface, const BodyOptions& options) {
  if (Status valid = options.lod.validate(); !valid) return fail(valid.error());
  SemanticBody body;
  body.lod = options.lod;
  const auto start = Clock::now();
  body.stack = sliceBody(surface, options.lod.sliceSpacingMm, options.threads);
  body.times.sliceMs = msSince(start);
  auto step = Clock::now();
  auto segmentation = segmentBody(body.stack, surface);
  if (!segmentation) return fail(segmentation.error());
  body.segmentation = std::move(*segmentation);
  body.times.segmentMs = msSince(step);
  step = Clock::now();
  auto measurements = measureBody(body.stack, body.segmentation, surface);
  if (!measurements) return fail(measurements.error());
  body.measurements = std::move(*measurements);
  body.times.measureMs = msSince(step);
  step = Clock::now();
  auto mesh = buildBodySurface(body.stack, body.segmentation, options.lod, options.threads);
  if (!mesh) return fail(mesh.error());
  body.surface = std::move(*mesh);
  body.times.surfaceMs = msSince(step);
  body.times.totalMs = msSince(start);
  return body;
}

std::string measurementsToJson(const Measurements& m) {
  nlohmann::json girths = nlohmann::json::object();
  for (const Girth& g : m.girths)
    girths[g.name] = {{"value", rounded(g.value)},
                      {"contour_length", rounded(g.contourLength)},
                      {"part", std::string(partName(g.part))},
                      {"plane", {{"point", point(g.point)}, {"normal", {g.normal.x(), g.normal.y(), g.normal.z()}}}},
                      {"bridged_fraction", std::round(double(g.bridged) * 100) / 100}};
  nlohmann::json lengths = nlohmann::json::object();
  for (const Length& l : m.lengths) {
    if (l.name == "stature") continue;
    nlohmann::json path = nlohmann::json::array();
    for (const Eigen::Vector3f& p : l.path) path.push_back(point(p));
    lengths[l.name] = {{"value", rounded(l.value)}, {"path", path}};
  }
  nlohmann::json landmarks = nlohmann::json::object();
  for (const Landmark& l : m.landmarks) landmarks[l.name] = point(l.position);
  const nlohmann::json doc = {{"format", "scanstation-measurements"}, {"version", 1},          {"units", "mm"},
                              {"stature", {{"value", rounded(m.stature)}}},                   {"girths", girths},
                              {"lengths", lengths},                                          {"landmarks", landmarks}};
  return doc.dump(1) + "\n";
}

std::string semanticToJson(const SemanticBody& body) {
  const Segmentation& s = body.segmentation;
  std::array<std::size_t, bodyPartCount> faces{};
  for (BodyPart p : body.surface.faceParts) ++faces[std::size_t(p)];
  nlohmann::json parts = nlohmann::json::array();
  for (std::size_t p = 0; p < bodyPartCount; ++p) parts.push_back({{"name", std::string(partName(BodyPart(p)))}, {"label", p}, {"faces", faces[p]}});
  nlohmann::json skeleton = nlohmann::json::object();
  for (const SkeletonChain& chain : body.measurements.skeleton) {
    nlohmann::json joints = nlohmann::json::array();
    for (const Eigen::Vector3f& j : chain.joints) joints.push_back(point(j));
    skeleton[std::string(partName(chain.part))] = joints;
  }
  nlohmann::json landmarks = nlohmann::json::object();
  for (const Landmark& l : body.measurements.landmarks) landmarks[l.name] = point(l.position);
  const nlohmann::json doc = {
      {"format", "scanstation-semantic-body"},
      {"version", 1},
      {"units", "mm"},
      {"parts", parts},
      {"levels",
       {{"floor", rounded(s.floorY)},
        {"crotch", rounded(s.crotchY)},
        {"left_armpit", rounded(s.armpitY[Left])},
        {"right_armpit", rounded(s.armpitY[Right])},
        {"neck", rounded(s.neckY)},
        {"crown", rounded(s.crownY)}}},
      {"landmarks", landmarks},
      {"skeleton", skeleton},
      {"sections", body.stack.slices.size()},
      {"mesh", {{"vertices", body.surface.mesh.vertices.size()}, {"triangles", body.surface.mesh.triangles.size()}}},
      {"lod", lodToJson(body.lod)},
  };
  return doc.dump(1) + "\n";
}

std::string bodyToPly(const BodySurface& surface) { return labelledMeshToPly(surface.mesh, surface.faceParts, "scanstation-body"); }

Status writeSemanticBody(const SemanticBody& body, const std::filesystem::path& dir) {
  auto out = StagingDirectory::create(dir);
  if (!out) return fail(out.error());
  if (Status ok = writeFileAtomically(out->path() / "body.ply", bodyToPly(body.surface)); !ok) return ok;
  if (Status ok = writeFileAtomically(out->path() / "semantic.json", semanticToJson(body)); !ok) return ok;
  if (Status ok = writeFileAtomically(out->path() / "measurements.json", measurementsToJson(body.measurements)); !ok) return ok;
  return out->commit();
}

}  // namespace scanstation::body
