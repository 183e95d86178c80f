#include "scanstation/rig/rig_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "scanstation/common/json_fields.hpp"

namespace scanstation {
namespace {

using nlohmann::json;

json matrixToJson(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

json modelToJson(const CameraModel& m) {
  return {{"width", m.width}, {"height", m.height}, {"fx", m.fx}, {"fy", m.fy},
          {"cx", m.cx},       {"cy", m.cy},         {"distortion", m.distortion}};
}

// A rotation matrix, checked here so that the message names its field ("rig.heads[2].rotation")
// rather than only the head validate() would name. Same tolerance as validate().
Result<Eigen::Matrix3d> rotationFromJson(const JsonFields& fields, const std::string& key) {
  auto rows = fields.array(key);
  if (!rows) return fail(rows.error());
  if (rows->size() != 3) return fail(ErrorCode::InvalidInput, fields.pathOf(key) + ": must be 3 rows of 3 numbers");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    const json& row = *(*rows)[r];
    if (!row.is_array() || row.size() != 3 || !std::ranges::all_of(row, [](const json& v) { return v.is_number(); }))
      return fail(ErrorCode::InvalidInput, fields.pathOf(key) + ": must be 3 rows of 3 numbers");
    for (int c = 0; c < 3; ++c) m(r, c) = row[c].get<double>();
  }
  if (!m.allFinite() || (m.transpose() * m - Eigen::Matrix3d::Identity()).norm() > 1e-6 || std::abs(m.determinant() - 1) > 1e-6)
    return fail(ErrorCode::InvalidInput, fields.pathOf(key) + ": must be a proper rotation matrix (orthonormal, determinant 1)");
  return m;
}

Result<Eigen::Vector3d> vectorFromJson(const JsonFields& fields, const std::string& key) {
  auto v = fields.numbers(key, 3);
  if (!v) return fail(v.error());
  return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
}

Result<CameraModel> modelFromJson(const JsonFields& f) {
  CameraModel m;
  auto width = f.integer("width", 1, 16384);
  if (!width) return fail(width.error());
  auto height = f.integer("height", 1, 16384);
  if (!height) return fail(height.error());
  m.width = int(*width);
  m.height = int(*height);
  for (auto [key, field] : {std::pair{"fx", &m.fx}, {"fy", &m.fy}, {"cx", &m.cx}, {"cy", &m.cy}}) {
    auto v = f.number(key);
    if (!v) return fail(v.error());
    *field = *v;
  }
  auto distortion = f.numbers("distortion", 5);
  if (!distortion) return fail(distortion.error());
  std::ranges::copy(*distortion, m.distortion.begin());
  return m;
}

Result<Head> headFromJson(const JsonFields& f) {
  Head head;
  auto id = f.string("id");
  if (!id) return fail(id.error());
  head.id = *id;
  auto serial = f.string("serial");
  if (!serial) return fail(serial.error());
  head.serial = *serial;
  auto rotation = rotationFromJson(f, "rotation");
  if (!rotation) return fail(rotation.error());
  auto position = vectorFromJson(f, "position_mm");
  if (!position) return fail(position.error());
  head.worldFromCamera = {*rotation, *position};

  auto camera = f.object("camera");
  if (!camera) return fail(camera.error());
  auto cameraModel = modelFromJson(*camera);
  if (!cameraModel) return fail(cameraModel.error());
  auto fps = camera->number("fps");
  if (!fps) return fail(fps.error());
  auto exposure = camera->integer("exposure_us", 1, 10'000'000);
  if (!exposure) return fail(exposure.error());
  head.camera = {*cameraModel, *fps, int(*exposure)};

  auto projector = f.object("projector");
  if (!projector) return fail(projector.error());
  auto projectorModel = modelFromJson(*projector);
  if (!projectorModel) return fail(projectorModel.error());
  auto projectorRotation = rotationFromJson(*projector, "rotation");
  if (!projectorRotation) return fail(projectorRotation.error());
  auto projectorPosition = vectorFromJson(*projector, "position_mm");
  if (!projectorPosition) return fail(projectorPosition.error());
  head.projector = {*projectorModel, {*projectorRotation, *projectorPosition}};
  return head;
}

}  // namespace

json rigToJson(const RigDefinition& rig) {
  json heads = json::array();
  for (const Head& h : rig.heads) {
    json camera = modelToJson(h.camera.model);
    camera["fps"] = h.camera.fps;
    camera["exposure_us"] = h.camera.exposureUs;
    json projector = modelToJson(h.projector.model);
    projector["rotation"] = matrixToJson(h.projector.cameraFromProjector.rotation);
    const auto& t = h.projector.cameraFromProjector.translation;
    projector["position_mm"] = {t.x(), t.y(), t.z()};
    const auto& p = h.worldFromCamera.translation;
    heads.push_back({{"id", h.id},
                     {"serial", h.serial},
                     {"rotation", matrixToJson(h.worldFromCamera.rotation)},
                     {"position_mm", {p.x(), p.y(), p.z()}},
                     {"camera", camera},
                     {"projector", projector}});
  }
  return {{"name", rig.name},
          {"volume", {{"radius_mm", rig.volume.radiusMm}, {"height_mm", rig.volume.heightMm}}},
          {"patterns",
           {{"gray_bits", rig.patterns.grayBits},
            {"phase_steps", rig.patterns.phaseSteps},
            {"phase_period_px", rig.patterns.phasePeriodPx}}},
          {"heads", heads},
          {"schedule", rig.schedule}};
}

Result<RigDefinition> rigFromJson(const json& value, const std::string& path) {
  auto f = JsonFields::of(value, path);
  if (!f) return fail(f.error());
  RigDefinition rig;
  auto name = f->string("name");
  if (!name) return fail(name.error());
  rig.name = *name;

  auto volume = f->object("volume");
  if (!volume) return fail(volume.error());
  auto radius = volume->number("radius_mm");
  if (!radius) return fail(radius.error());
  auto height = volume->number("height_mm");
  if (!height) return fail(height.error());
  rig.volume = {*radius, *height};

  auto patterns = f->object("patterns");
  if (!patterns) return fail(patterns.error());
  auto bits = patterns->integer("gray_bits", 1, 16);
  if (!bits) return fail(bits.error());
  auto steps = patterns->integer("phase_steps", 3, 16);
  if (!steps) return fail(steps.error());
  auto period = patterns->number("phase_period_px");
  if (!period) return fail(period.error());
  rig.patterns = {int(*bits), int(*steps), *period};

  auto heads = f->array("heads");
  if (!heads) return fail(heads.error());
  for (std::size_t i = 0; i < heads->size(); ++i) {
    auto headFields = JsonFields::of(*(*heads)[i], f->pathOf("heads") + "[" + std::to_string(i) + "]");
    if (!headFields) return fail(headFields.error());
    auto head = headFromJson(*headFields);
    if (!head) return fail(head.error());
    rig.heads.push_back(std::move(*head));
  }

  auto groups = f->array("schedule");
  if (!groups) return fail(groups.error());
  for (std::size_t g = 0; g < groups->size(); ++g) {
    const json& group = *(*groups)[g];
    if (!group.is_array() || !std::ranges::all_of(group, [](const json& v) { return v.is_string(); }))
      return fail(ErrorCode::InvalidInput, f->pathOf("schedule") + "[" + std::to_string(g) + "]: must be an array of head ids");
    rig.schedule.push_back(group.get<std::vector<std::string>>());
  }

  if (auto ok = validate(rig); !ok) return fail(ok.error().context(path.empty() ? "rig" : path));
  return rig;
}

}  // namespace scanstation
