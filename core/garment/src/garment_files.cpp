#include "scanstation/garment/garment_files.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "scanstation/body/body_files.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/common/json_fields.hpp"

namespace scanstation::garment {

namespace {

constexpr std::string_view plyKind = "scanstation-garment";

}  // namespace

std::string garmentToJson(const Garment& garment, const GarmentRecord& record) {
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& [name, value] : garment.parameters) parameters[name] = std::round(double(value) * 10) / 10;
  nlohmann::json doc = {{"format", "scanstation-garment"},
                        {"version", 1},
                        {"units", "mm"},
                        {"name", garment.name},
                        {"colour", {std::round(garment.colour[0] * 1000) / 1000, std::round(garment.colour[1] * 1000) / 1000,
                                    std::round(garment.colour[2] * 1000) / 1000, std::round(garment.colour[3] * 1000) / 1000}},
                        {"parameters", parameters},
                        {"body", record.body},
                        {"mesh", {{"file", "garment.ply"}, {"vertices", garment.mesh.vertices.size()}, {"triangles", garment.mesh.triangles.size()}}}};
  doc["worn_over"] = record.wornOver ? nlohmann::json(*record.wornOver) : nlohmann::json(nullptr);
  return doc.dump(1) + "\n";
}

std::string garmentToPly(const Garment& garment) { return body::labelledMeshToPly(garment.mesh, garment.faceParts, plyKind); }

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
  if (!doc.is_object() || doc.value("format", "") != "scanstation-garment")
    return fail(ErrorCode::InvalidInput, jsonPath.string() + ": not a scanstation-garment document");
  if (doc.value("version", 0) != 1)
    return fail(ErrorCode::Unsupported, fmt::format("{}: version {} (this build reads version 1)", jsonPath.string(), doc.value("version", 0)));
  auto fields = JsonFields::of(doc, "");
  if (!fields) return fail(in(fields.error()));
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
  auto ply = readFile(plyPath);
  if (!ply) return fail(ply.error());
  auto surface = body::parseLabelledMeshPly(*ply, plyPath.string(), plyKind);
  if (!surface) return fail(surface.error());
  garment.mesh = std::move(surface->mesh);
  garment.faceParts = std::move(surface->faceParts);
  return garment;
}

}  // namespace scanstation::garment
