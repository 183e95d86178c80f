// `scanstation garments` (the library), `scanstation dress` (one garment fitted on a body) and
// `scanstation sketch` (a garment from a sketched outline, or an edit of its control points).
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>

#include "commands.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/garment/fit.hpp"
#include "scanstation/garment/garment_files.hpp"
#include "scanstation/server/body_glb.hpp"
#include "scanstation/server/dressing.hpp"

namespace scanstation::cli {
namespace {

// "ease=25": the name and the number.
Result<std::pair<std::string, float>> parseParameter(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos || equals == 0) return fail(ErrorCode::InvalidInput, "--param " + text + ": expected NAME=VALUE");
  const std::string value = text.substr(equals + 1);
  char* end = nullptr;
  const float number = std::strtof(value.c_str(), &end);
  if (value.empty() || *end != '\0') return fail(ErrorCode::InvalidInput, "--param " + text + ": '" + value + "' is not a number");
  return std::pair{text.substr(0, equals), number};
}

// "hem=-200,930:200,934": the edge and the stroke's points (x,y in the front view, mm).
Result<std::pair<std::string, std::vector<body::Point2>>> parseStroke(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos || equals == 0) return fail(ErrorCode::InvalidInput, "--stroke " + text + ": expected EDGE=X,Y:X,Y[:...]");
  std::vector<body::Point2> points;
  std::size_t at = equals + 1;
  while (at <= text.size()) {
    const std::size_t colon = std::min(text.find(':', at), text.size());
    const std::string point = text.substr(at, colon - at);
    float x = 0, y = 0;
    char tail = 0;
    if (std::sscanf(point.c_str(), "%f,%f%c", &x, &y, &tail) != 2)
      return fail(ErrorCode::InvalidInput, "--stroke " + text + ": '" + point + "' is not a point X,Y");
    points.emplace_back(x, y);
    at = colon + 1;
  }
  return std::pair{text.substr(0, equals), std::move(points)};
}

struct Body {
  body::StoredBody stored;
  garment::BodyLevels levels;
};

Result<Body> loadBody(const std::filesystem::path& dir) {
  Body b;
  auto stored = body::readSemanticBody(dir);
  if (!stored) return fail(stored.error());
  b.stored = std::move(*stored);
  auto levels = garment::bodyLevels(b.stored.levels, b.stored.measurements);
  if (!levels) return fail(levels.error().context(dir.string()));
  b.levels = *levels;
  return b;
}

Result<garment::Parameters> overrides(const DressArguments& args, const garment::GarmentSpec& spec, const garment::DressForm& form) {
  garment::Parameters out;
  for (const std::string& p : args.parameters) {
    auto parsed = parseParameter(p);
    if (!parsed) return fail(parsed.error());
    out[parsed->first] = parsed->second;
  }
  for (const std::string& s : args.strokes) {
    auto parsed = parseStroke(s);
    if (!parsed) return fail(parsed.error());
    auto height = server::edgeFromStroke(spec, form, parsed->first, parsed->second);
    if (!height) return fail(height.error().context("--stroke " + s));
    out[parsed->first] = *height;
  }
  return out;
}

// DIR/scene.glb and DIR/scene.obj + scene.mtl: the body, the garment beneath (if any) and the new one.
Status writeScene(const std::filesystem::path& dir, const body::BodySurface& surface, const garment::Garment* under,
                  const garment::Garment& garment) {
  Scene scene{{server::bodySceneMesh(surface)}};
  if (under) scene.meshes.push_back(server::garmentSceneMesh(*under));
  scene.meshes.push_back(server::garmentSceneMesh(garment));
  auto glb = sceneToGlb(scene);
  if (!glb) return fail(glb.error());
  if (Status s = writeFile(dir / "scene.glb", std::as_bytes(std::span(*glb))); !s) return s;
  return writeSceneObj(dir / "scene.obj", scene);
}

// "3:5=120.5,980": the curve, the control point and where it goes.
Result<garment::ControlPointMove> parseMove(const std::string& text) {
  unsigned curve = 0, point = 0;
  float x = 0, y = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%u:%u=%f,%f%c", &curve, &point, &x, &y, &tail) != 4)
    return fail(ErrorCode::InvalidInput, "--move " + text + ": expected CURVE:INDEX=X,Y");
  return garment::ControlPointMove{curve, point, {x, y}};
}

// The outline to build: recognised from a strokes document, or an edited garment's with its moves.
Result<garment::SketchOutline> outlineOf(const SketchArguments& args, const garment::DressForm& form) {
  if (args.strokes) {
    auto text = readFile(*args.strokes);
    if (!text) return fail(text.error());
    auto sketch = garment::parseSketch(*text);
    if (!sketch) return fail(sketch.error().context(args.strokes->string()));
    auto outline = garment::recogniseSketch(*sketch, form);
    if (!outline) return fail(outline.error().context(args.strokes->string()));
    return outline;
  }
  if (!args.edit) return fail(ErrorCode::InvalidInput, "give --strokes FILE, or --edit DIR with --move");
  auto edited = garment::readGarment(*args.edit);
  if (!edited) return fail(edited.error());
  if (!edited->sketch) return fail(ErrorCode::InvalidInput, args.edit->string() + ": not a sketched garment (it has no outline to edit)");
  garment::SketchOutline outline = std::move(*edited->sketch);
  for (const std::string& m : args.moves) {
    auto move = parseMove(m);
    if (!move) return fail(move.error());
    if (Status s = garment::moveControlPoint(outline, *move); !s) return fail(s.error().context("--move " + m));
  }
  return outline;
}

}  // namespace

int runGarments(const GarmentsArguments& args) {
  std::optional<Body> body;
  if (args.body) {
    auto loaded = loadBody(*args.body);
    if (!loaded) return reportError("garments", loaded.error().message);
    body = std::move(*loaded);
  }
  for (const garment::GarmentSpec& g : garment::garmentLibrary()) {
    std::printf("%s: %s\n", g.name.c_str(), g.description.c_str());
    // Without a body, the edges' numbers are those of a 1750 mm figure; their rules say how they follow a body.
    const garment::BodyLevels levels = body ? body->levels : server::genericBodyLevels();
    for (const garment::ParameterSpec& p : garment::garmentParameters(g, levels))
      std::printf("  %-12s default %7.1f %-6s range %7.1f to %7.1f   %s\n", p.name.c_str(), p.value, p.unit.c_str(), p.min, p.max, p.description.c_str());
  }
  if (!body) std::printf("(edges as on a 1750 mm body; --body DIR gives them on that body)\n");
  return 0;
}

int runDress(const DressArguments& args) {
  auto body = loadBody(args.body);
  if (!body) return reportError("dress", body.error().message);
  auto form = garment::DressForm::create(body->stored.surface, body->levels);
  if (!form) return reportError("dress", form.error().message);
  auto spec = garment::findGarment(args.garment);
  if (!spec) return reportError("dress", spec.error().message);
  auto given = overrides(args, **spec, *form);
  if (!given) return reportError("dress", given.error().message);
  auto parameters = garment::resolveParameters(**spec, form->levels(), *given);
  if (!parameters) return reportError("dress", parameters.error().message);
  std::optional<garment::Garment> under;
  if (args.layerOver) {
    auto loaded = garment::readGarment(*args.layerOver);
    if (!loaded) return reportError("dress", loaded.error().message);
    under = std::move(*loaded);
  }
  auto fitted = garment::fitGarment(*form, **spec, *parameters, under ? &*under : nullptr);
  if (!fitted) return reportError("dress", fitted.error().message);

  auto out = StagingDirectory::create(args.out);
  if (!out) return reportError("dress", out.error().message);
  const garment::GarmentRecord record{args.body.string(), args.layerOver ? std::optional(args.layerOver->string()) : std::nullopt};
  if (Status s = garment::writeGarmentFiles(fitted->garment, record, out->path()); !s) return reportError("dress", s.error().message);
  if (Status s = writeScene(out->path(), body->stored.surface, under ? &*under : nullptr, fitted->garment); !s)
    return reportError("dress", s.error().message);
  if (Status s = out->commit(); !s) return reportError("dress", s.error().message);
  const garment::FitTimes& t = fitted->times;
  std::printf("wrote %s: %s, %zu triangles; pattern %.1f ms, refined %.1f ms, kept outside the body%s in %.1f ms\n", args.out.c_str(),
              fitted->garment.name.c_str(), fitted->garment.mesh.triangles.size(), t.patternMs, t.refineMs, under ? " and the garment beneath" : "",
              t.penetrationMs);
  return 0;
}

int runSketch(const SketchArguments& args) {
  auto body = loadBody(args.body);
  if (!body) return reportError("sketch", body.error().message);
  auto form = garment::DressForm::create(body->stored.surface, body->levels);
  if (!form) return reportError("sketch", form.error().message);
  auto outline = outlineOf(args, *form);
  if (!outline) return reportError("sketch", outline.error().message);
  if (args.tension) outline->tension = *args.tension;
  // An edit is worn over what the garment it edits was worn over, unless told otherwise.
  std::optional<std::filesystem::path> layerOver = args.layerOver;
  if (args.edit && !layerOver) {
    auto record = garment::readGarmentRecord(*args.edit);
    if (!record) return reportError("sketch", record.error().message);
    if (record->wornOver) layerOver = *record->wornOver;
  }
  std::optional<garment::Garment> under;
  if (layerOver) {
    auto loaded = garment::readGarment(*layerOver);
    if (!loaded) return reportError("sketch", loaded.error().message);
    under = std::move(*loaded);
  }
  auto fitted = garment::fitSketch(*form, *outline, args.density, under ? &*under : nullptr);
  if (!fitted) return reportError("sketch", fitted.error().message);

  auto out = StagingDirectory::create(args.out);
  if (!out) return reportError("sketch", out.error().message);
  const garment::GarmentRecord record{args.body.string(), layerOver ? std::optional(layerOver->string()) : std::nullopt};
  if (Status s = garment::writeGarmentFiles(fitted->garment, record, out->path()); !s) return reportError("sketch", s.error().message);
  if (Status s = writeScene(out->path(), body->stored.surface, under ? &*under : nullptr, fitted->garment); !s)
    return reportError("sketch", s.error().message);
  if (Status s = out->commit(); !s) return reportError("sketch", s.error().message);
  for (const std::string& note : outline->notes) std::fprintf(stderr, "scanstation sketch: note: %s\n", note.c_str());
  const garment::FitTimes& t = fitted->times;
  std::printf("wrote %s: %s from %zu curves, %zu triangles; coarse %.1f ms, refined %.1f ms, kept outside the body in %.1f ms\n", args.out.c_str(),
              fitted->garment.name.c_str(), outline->curves.size(), fitted->garment.mesh.triangles.size(), t.patternMs, t.refineMs, t.penetrationMs);
  return 0;
}

}  // namespace scanstation::cli
