#include "scanstation/garment/garment_files.hpp"

#include <fmt/format.h>
#include <cmath>
#include <nlohmann/json.hpp>

#include "scanstation/body/body_files.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/common/json_fields.hpp"

namespace scanstation::garment {

namespace {

constexpr std::string_view plyKind = "scanstation-garment";

double rounded(float v, double unit) { return std::round(double(v) / unit) * unit; }

nlohmann::json outlineToJson(const SketchOutline& outline) {
  nlohmann::json curves = nlohmann::json::array();
  for (const SketchCurve& c : outline.curves) {
    nlohmann::json controls = nlohmann::json::array();
    for (const body::Point2& p : c.spline.controls) controls.push_back({rounded(p.x(), 0.01), rounded(p.y(), 0.01)});
    curves.push_back({{"segment", segmentName(c.segment)},
                      {"role", roleName(c.role)},
                      {"inner", c.inner},
                      {"spline_tension", rounded(c.spline.tension, 0.001)},
                      {"controls", controls}});
  }
  return {{"category", categoryName(outline.category)},
          {"tension", rounded(outline.tension, 0.001)},
          {"curves", curves},
          {"notes", outline.notes}};
}

template <typename E>
Result<E> enumNamed(const JsonFields& fields, const std::string& key, std::initializer_list<E> values,
                    std::string_view (*nameOf)(E)) {
  auto name = fields.string(key);
  if (!name) return fail(name.error());
  for (E v : values)
    if (nameOf(v) == *name) return v;
  return fail(ErrorCode::InvalidInput, fmt::format("{}: '{}' is not one this build knows", fields.pathOf(key), *name));
}

Result<SketchOutline> outlineFromJson(const JsonFields& sketch) {
  SketchOutline out;
  auto category = sketch.string("category");
  if (!category) return fail(category.error());
  auto parsedCategory = categoryFromName(*category);
  if (!parsedCategory) return fail(parsedCategory.error().context(sketch.pathOf("category")));
  out.category = *parsedCategory;
  auto tension = sketch.number("tension");
  if (!tension) return fail(tension.error());
  if (!(*tension >= 0 && *tension <= 1))
    return fail(ErrorCode::InvalidInput, sketch.pathOf("tension") + ": must be from 0 to 1");
  out.tension = float(*tension);
  auto curves = sketch.array("curves");
  if (!curves) return fail(curves.error());
  for (std::size_t i = 0; i < curves->size(); ++i) {
    auto c = JsonFields::of(*(*curves)[i], fmt::format("{}[{}]", sketch.pathOf("curves"), i));
    if (!c) return fail(c.error());
    SketchCurve curve;
    auto segment =
        enumNamed(*c, "segment", {SketchSegment::Trunk, SketchSegment::LeftArm, SketchSegment::RightArm}, segmentName);
    if (!segment) return fail(segment.error());
    auto role = enumNamed(
        *c, "role",
        {CurveRole::LowSide, CurveRole::HighSide, CurveRole::BottomEdge, CurveRole::TopEdge, CurveRole::Strap},
        roleName);
    if (!role) return fail(role.error());
    auto splineTension = c->number("spline_tension");
    if (!splineTension) return fail(splineTension.error());
    auto controls = c->array("controls");
    if (!controls) return fail(controls.error());
    curve.segment = *segment, curve.role = *role;
    // Looked up, not indexed: [] of a const object reads past its end where the key is missing
    // (fuzz/regressions/garment_json).
    const nlohmann::json& curveJson = *(*curves)[i];
    const auto inner = curveJson.find("inner");
    if (inner == curveJson.end() || !inner->is_boolean())
      return fail(ErrorCode::InvalidInput, c->pathOf("inner") + ": must be true or false");
    curve.inner = inner->get<bool>();
    if (!(*splineTension >= 0 && *splineTension <= 1))
      return fail(ErrorCode::InvalidInput, c->pathOf("spline_tension") + ": must be from 0 to 1");
    curve.spline.tension = float(*splineTension);
    for (std::size_t k = 0; k < controls->size(); ++k) {
      const nlohmann::json& p = *(*controls)[k];
      const auto coordinate = [&](std::size_t j) {
        return p.is_array() && p.size() == 2 && p[j].is_number() &&
               std::abs(p[j].get<double>()) <= maxSketchCoordinateMm;
      };
      if (!coordinate(0) || !coordinate(1))
        return fail(ErrorCode::InvalidInput, fmt::format("{}.controls[{}]: must be [x, y], each within {} mm",
                                                         c->path(), k, maxSketchCoordinateMm));
      curve.spline.controls.emplace_back(p[0].get<float>(), p[1].get<float>());
    }
    if (curve.spline.controls.size() < 2)
      return fail(ErrorCode::InvalidInput, c->path() + ".controls: a curve needs two control points at least");
    out.curves.push_back(std::move(curve));
  }
  if (sketch.has("notes")) {
    auto notes = sketch.array("notes");
    if (!notes) return fail(notes.error());
    for (std::size_t i = 0; i < notes->size(); ++i) {
      if (!(*notes)[i]->is_string())
        return fail(ErrorCode::InvalidInput, fmt::format("{}[{}]: must be a string", sketch.pathOf("notes"), i));
      out.notes.push_back((*notes)[i]->get<std::string>());
    }
  }
  return out;
}

}  // namespace

std::string garmentToJson(const Garment& garment, const GarmentRecord& record) {
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& [name, value] : garment.parameters) parameters[name] = std::round(double(value) * 10) / 10;
  nlohmann::json doc = {{"format", "scanstation-garment"},
                        {"version", 1},
                        {"units", "mm"},
                        {"name", garment.name},
                        {"colour",
                         {std::round(garment.colour[0] * 1000) / 1000, std::round(garment.colour[1] * 1000) / 1000,
                          std::round(garment.colour[2] * 1000) / 1000, std::round(garment.colour[3] * 1000) / 1000}},
                        {"parameters", parameters},
                        {"body", record.body},
                        {"mesh",
                         {{"file", "garment.ply"},
                          {"vertices", garment.mesh.vertices.size()},
                          {"triangles", garment.mesh.triangles.size()}}}};
  if (garment.sketch) doc["sketch"] = outlineToJson(*garment.sketch);
  doc["worn_over"] = record.wornOver ? nlohmann::json(*record.wornOver) : nlohmann::json(nullptr);
  return doc.dump(1) + "\n";
}

std::string sketchOutlineToJson(const SketchOutline& outline) { return outlineToJson(outline).dump(); }

std::string garmentToPly(const Garment& garment) {
  return body::labelledMeshToPly(garment.mesh, garment.faceParts, plyKind);
}

Status writeGarmentFiles(const Garment& garment, const GarmentRecord& record, const std::filesystem::path& dir) {
  if (Status s = writeFileAtomically(dir / "garment.ply", garmentToPly(garment)); !s) return s;
  return writeFileAtomically(dir / "garment.json", garmentToJson(garment, record));
}

Result<Garment> readGarment(const std::filesystem::path& dir) {
  const std::filesystem::path jsonPath = dir / "garment.json", plyPath = dir / "garment.ply";
  auto text = readFile(jsonPath);
  if (!text) return fail(text.error());
  const nlohmann::json doc = nlohmann::json::parse(*text, nullptr, false);
  auto in = [&](const Error& e) { return Error{e.code, jsonPath.string() + ": " + e.message}; };
  if (doc.is_discarded()) return fail(ErrorCode::InvalidInput, jsonPath.string() + ": not valid JSON");
  // Types are checked before values are read: nlohmann's value() throws on a "format" that is
  // not a string or a "version" that is not a number (fuzz/regressions/garment_json).
  auto fields = JsonFields::of(doc, "");
  auto format = fields ? fields->string("format") : fail(fields.error());
  if (!format || *format != "scanstation-garment")
    return fail(ErrorCode::InvalidInput, jsonPath.string() + ": not a scanstation-garment document");
  auto version = fields->integer("version", INT64_MIN, INT64_MAX);
  if (!version) return fail(in(version.error()));
  if (*version != 1)
    return fail(ErrorCode::Unsupported,
                fmt::format("{}: version {} (this build reads version 1)", jsonPath.string(), *version));
  Garment garment;
  auto name = fields->string("name");
  if (!name) return fail(in(name.error()));
  garment.name = *name;
  auto colour = fields->numbers("colour", 4);
  if (!colour) return fail(in(colour.error()));
  for (std::size_t i = 0; i < 4; ++i) garment.colour[i] = float((*colour)[i]);
  auto parameters = fields->object("parameters");
  if (!parameters) return fail(in(parameters.error()));
  for (const auto& [key, value] : doc["parameters"].items()) {
    auto v = parameters->number(key);
    if (!v) return fail(in(v.error()));
    garment.parameters[key] = float(*v);
  }
  if (fields->has("sketch")) {
    auto sketch = fields->object("sketch");
    if (!sketch) return fail(in(sketch.error()));
    auto outline = outlineFromJson(*sketch);
    if (!outline) return fail(in(outline.error()));
    garment.sketch = std::move(*outline);
  }
  auto ply = readFile(plyPath);
  if (!ply) return fail(ply.error());
  auto surface = body::parseLabelledMeshPly(*ply, plyPath.string(), plyKind);
  if (!surface) return fail(surface.error());
  garment.mesh = std::move(surface->mesh);
  garment.faceParts = std::move(surface->faceParts);
  return garment;
}

Result<GarmentRecord> readGarmentRecord(const std::filesystem::path& dir) {
  const std::filesystem::path jsonPath = dir / "garment.json";
  auto text = readFile(jsonPath);
  if (!text) return fail(text.error());
  auto doc = parseJson(*text);
  if (!doc) return fail(doc.error().context(jsonPath.string()));
  auto fields = JsonFields::of(*doc, "");
  if (!fields) return fail(fields.error().context(jsonPath.string()));
  auto body = fields->string("body");
  if (!body) return fail(body.error().context(jsonPath.string()));
  GarmentRecord record{*body, std::nullopt};
  if (fields->has("worn_over") && !(*doc)["worn_over"].is_null()) {
    auto over = fields->string("worn_over");
    if (!over) return fail(over.error().context(jsonPath.string()));
    record.wornOver = *over;
  }
  return record;
}

}  // namespace scanstation::garment
