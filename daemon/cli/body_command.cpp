#include <cstdio>
#include <cstdlib>

#include "commands.hpp"
#include "scanstation/body/semantic_body.hpp"
#include "scanstation/io/cloud_ply.hpp"
#include "scanstation/io/mesh_obj.hpp"

namespace scanstation::cli {
namespace {

// "torso=18": the part and the number; "arms" and "legs" stand for both sides.
Status applyPartValue(body::LevelOfDetail& lod, const std::string& assignment, bool sector) {
  const auto equals = assignment.find('=');
  const std::string option = sector ? "--sector" : "--tolerance";
  if (equals == std::string::npos) return fail(ErrorCode::InvalidInput, option + " " + assignment + ": expected PART=VALUE");
  const std::string part = assignment.substr(0, equals), text = assignment.substr(equals + 1);
  char* end = nullptr;
  const float value = std::strtof(text.c_str(), &end);
  if (text.empty() || *end != '\0') return fail(ErrorCode::InvalidInput, option + " " + assignment + ": '" + text + "' is not a number");
  bool matched = false;
  for (std::size_t p = 0; p < body::bodyPartCount; ++p) {
    const std::string name(body::partName(body::BodyPart(p)));
    if (name == part || (part == "arms" && name.ends_with("_arm")) || (part == "legs" && name.ends_with("_leg"))) {
      (sector ? lod.parts[p].sectorDegrees : lod.parts[p].tolerance) = value;
      matched = true;
    }
  }
  if (!matched)
    return fail(ErrorCode::InvalidInput, option + " " + assignment + ": '" + part +
                                             "' is not a part (head, chest, torso, arms, legs, left_arm, right_arm, left_leg, right_leg)");
  return {};
}

Result<body::LevelOfDetail> levelOfDetail(const BodyArguments& args) {
  body::LevelOfDetail lod;
  if (args.lodFile) {
    auto loaded = body::loadLevelOfDetail(*args.lodFile);
    if (!loaded) return fail(loaded.error());
    lod = *loaded;
  }
  if (args.spacing) lod.sliceSpacingMm = *args.spacing;
  if (args.maxDeviation) lod.maxDeviationMm = *args.maxDeviation;
  for (const std::string& s : args.sectors)
    if (Status ok = applyPartValue(lod, s, true); !ok) return fail(ok.error());
  for (const std::string& t : args.tolerances)
    if (Status ok = applyPartValue(lod, t, false); !ok) return fail(ok.error());
  if (Status ok = lod.validate(); !ok) return fail(ok.error());
  return lod;
}

Result<std::unique_ptr<body::SurfaceSections>> openInput(const BodyArguments& args) {
  if (args.fromMesh) {
    auto mesh = readObj(args.input);
    if (!mesh) return fail(mesh.error());
    auto sections = body::meshSections(*mesh);
    if (!sections) return fail(sections.error().context(args.input.string()));
    return sections;
  }
  auto cloud = readCloudPly(args.input);
  if (!cloud) {
    if (args.input.extension() == ".obj") return fail(cloud.error().context("is it a mesh? then give --from-mesh"));
    return fail(cloud.error());
  }
  auto sections = body::cloudSections(*cloud);
  if (!sections) return fail(sections.error().context(args.input.string()));
  return sections;
}

}  // namespace

int runBody(const BodyArguments& args) {
  auto lod = levelOfDetail(args);
  if (!lod) return reportError("body", lod.error().message);
  auto sections = openInput(args);
  if (!sections) return reportError("body", sections.error().message);
  auto built = body::buildSemanticBody(**sections, {*lod, args.threads});
  if (!built) return reportError("body", args.input.string() + ": " + built.error().message);
  if (Status ok = body::writeSemanticBody(*built, args.out); !ok) return reportError("body", ok.error().message);

  const body::Measurements& m = built->measurements;
  const body::BodyTimes& t = built->times;
  std::printf("wrote %s: %zu vertices, %zu triangles, %.0f ms (slice %.0f, segment %.0f, measure %.0f, surface %.0f)\n",
              args.out.c_str(), built->surface.mesh.vertices.size(), built->surface.mesh.triangles.size(), t.totalMs, t.sliceMs,
              t.segmentMs, t.measureMs, t.surfaceMs);
  std::printf("  stature %.1f mm, inseam %.1f mm", m.stature, m.length("inseam")->value);
  for (const char* name : {"chest", "waist", "hip"}) std::printf(", %s %.1f mm", name, m.girth(name)->value);
  std::printf("\n");
  return 0;
}

}  // namespace scanstation::cli
