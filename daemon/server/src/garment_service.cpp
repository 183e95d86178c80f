#include "scanstation/server/garment_service.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <deque>

#include "scanstation/common/files.hpp"
#include "scanstation/common/logging.hpp"
#include "scanstation/garment/fit.hpp"
#include "scanstation/garment/garment_files.hpp"
#include "scanstation/server/access.hpp"
#include "scanstation/server/body_glb.hpp"
#include "scanstation/server/dressing.hpp"

namespace scanstation::server {
namespace {

namespace fs = std::filesystem;
constexpr std::size_t kGarmentIdBytes = 8;
// Dress forms kept at once: the kiosk's scan and a few an operator looks at. Each holds a body
// surface with its distance field (tens of megabytes).
constexpr std::size_t kKeptDressings = 4;
// A sketched garment's levels of subdivision unless the client asks for others: smooth enough
// for the kiosk's view, quick enough for a drag.
constexpr float kDefaultSketchDensity = 2;
constexpr float kMaxSketchDensity = 3;

const char* kindName(garment::ParameterKind kind) {
  switch (kind) {
    case garment::ParameterKind::Ease:
      return "ease";
    case garment::ParameterKind::Edge:
      return "edge";
    case garment::ParameterKind::Density:
      return "density";
  }
  return "ease";
}

nlohmann::json parametersToJson(const garment::Parameters& parameters) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, value] : parameters) out[name] = value;
  return out;
}

garment::Parameters parametersFromRow(const GarmentRow& row) {
  garment::Parameters out;
  const nlohmann::json stored = nlohmann::json::parse(row.parameters, nullptr, false);
  if (stored.is_object())
    for (const auto& [name, value] : stored.items())
      if (value.is_number()) out[name] = value.get<float>();
  return out;
}

Status checkTension(float tension) {
  if (tension >= 0 && tension <= 1) return {};
  return fail(ErrorCode::InvalidInput, "tension: must be from 0 to 1 (how taut the garment spans the body's hollows)");
}

Status checkDensity(float density) {
  if (density >= 0 && density <= kMaxSketchDensity && density == std::floor(density)) return {};
  return fail(ErrorCode::InvalidInput, "density: must be a whole number from 0 to 3 (levels of subdivision)");
}

}  // namespace

std::optional<std::array<float, 4>> linearColour(std::string_view css) {
  if (css.size() != 7 || css[0] != '#' ||
      !std::ranges::all_of(css.substr(1), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); }))
    return std::nullopt;
  std::array<float, 4> linear{0, 0, 0, 1};
  for (std::size_t i = 0; i < 3; ++i) {
    // The sRGB transfer function, undone: glTF's base colour is linear.
    const float srgb = float(std::stoi(std::string(css.substr(1 + 2 * i, 2)), nullptr, 16)) / 255.0f;
    linear[i] = srgb <= 0.04045f ? srgb / 12.92f : std::pow((srgb + 0.055f) / 1.055f, 2.4f);
  }
  return linear;
}

namespace {

Status checkColour(const std::optional<std::string>& colour) {
  if (!colour || colour->empty() || linearColour(*colour)) return {};
  return fail(ErrorCode::InvalidInput, "colour: '" + *colour + "' is not #rrggbb (sRGB, as CSS writes it)");
}

}  // namespace

struct GarmentService::Dressing {
  body::StoredBody body;
  std::optional<garment::DressForm> form;            // on body.surface, which therefore never moves
  std::map<std::string, garment::Garment> garments;  // by id, each at its row's revision
};

nlohmann::json garmentToJson(const GarmentRow& g) {
  nlohmann::json out{{"id", g.id},
                     {"scan", g.scanId},
                     {"pattern", g.pattern},
                     {"params", nlohmann::json::parse(g.parameters, nullptr, false)},
                     {"over", g.over.empty() ? nlohmann::json(nullptr) : nlohmann::json(g.over)},
                     {"revision", g.revision},
                     {"created_at", rfc3339(g.createdAtMs)},
                     {"updated_at", rfc3339(g.updatedAtMs)}};
  if (g.sketched()) out["sketch"] = nlohmann::json::parse(g.sketch, nullptr, false);
  out["colour"] = g.colour.empty() ? nlohmann::json(nullptr) : nlohmann::json(g.colour);
  return out;
}

GarmentService::GarmentService(Store& store, EventBus& events) : store_(store), events_(events) {}

GarmentService::~GarmentService() = default;

Result<std::shared_ptr<GarmentService::Dressing>> GarmentService::dressing(const std::string& scanId) {
  auto scan = store_.findScan(scanId);
  if (!scan) return fail(scan.error());
  if (!*scan) return fail(ErrorCode::NotFound, "no scan " + scanId);
  if ((*scan)->state != ScanState::Ready)
    return fail(ErrorCode::InvalidState, "scan " + scanId + " is " + std::string(toString((*scan)->state)) +
                                             ": garments need its body, which a ready scan has");
  {
    std::lock_guard kept(keptMutex_);
    if (auto found = dressings_.find(scanId); found != dressings_.end()) {
      std::erase(recent_, scanId);
      recent_.push_back(scanId);
      return found->second;
    }
  }

  auto made = std::make_shared<Dressing>();
  // Opened into a work folder (RAM) for the reader, which goes once the body is read.
  auto opened = store_.openScanFolder(scanId, "body");
  if (!opened) return fail(opened.error());
  auto stored = body::readSemanticBody(opened->path());
  if (!stored) return fail(stored.error());
  made->body = std::move(*stored);
  auto levels = garment::bodyLevels(made->body.levels, made->body.measurements);
  if (!levels) return fail(levels.error().context("scan " + scanId));
  auto form = garment::DressForm::create(made->body.surface, *levels);
  if (!form) return fail(form.error().context("scan " + scanId));
  made->form.emplace(std::move(*form));

  std::lock_guard kept(keptMutex_);
  // Kept only if the scan is still there: a deletion that finished while the body was read has
  // already forgotten the scan, and would not again.
  auto still = store_.findScan(scanId);
  if (!still) return fail(still.error());
  if (!*still) return fail(ErrorCode::NotFound, "no scan " + scanId + " (it was deleted)");
  std::erase(recent_, scanId);
  recent_.push_back(scanId);
  if (recent_.size() > kKeptDressings) {
    dressings_.erase(recent_.front());
    recent_.erase(recent_.begin());
  }
  return dressings_[scanId] = std::move(made);
}

Result<const garment::Garment*> GarmentService::fitted(Dressing& dressing, const GarmentRow& row) {
  if (auto kept = dressing.garments.find(row.id); kept != dressing.garments.end()) return &kept->second;
  auto opened = store_.openScanFolder(row.scanId, Store::garmentPath(row));
  if (!opened) return fail(opened.error());
  auto read = garment::readGarment(opened->path());
  if (!read) return fail(read.error());
  return &(dressing.garments[row.id] = std::move(*read));
}

Result<GarmentService::Cut> GarmentService::patternCut(const Dressing& dressing, const GarmentRow& row,
                                                       garment::Parameters base, const GarmentRequest& request) const {
  if (request.sketch || !request.moves.empty() || request.tension || request.density)
    return fail(ErrorCode::InvalidInput,
                "a " + row.pattern +
                    " from the library takes params and strokes; moves, tension and density are a sketched garment's");
  auto spec = garment::findGarment(row.pattern);
  if (!spec) return fail(spec.error().context("pattern"));
  for (const auto& [name, value] : request.parameters) base[name] = value;
  for (const auto& [edge, stroke] : request.strokes) {
    auto height = edgeFromStroke(**spec, *dressing.form, edge, stroke);
    if (!height) return fail(height.error().context("strokes." + edge));
    base[edge] = *height;
  }
  auto parameters = garment::resolveParameters(**spec, dressing.form->levels(), base);
  if (!parameters) return fail(parameters.error());
  return Cut{*spec, std::move(*parameters), std::nullopt};
}

Result<GarmentService::Cut> GarmentService::sketchCut(Dressing& dressing, const GarmentRow& row,
                                                      const GarmentRequest& request) {
  if (!request.parameters.empty() || !request.strokes.empty())
    return fail(ErrorCode::InvalidInput,
                "a sketched garment takes moves of its control points, tension and density; params and strokes are a "
                "library pattern's");
  garment::SketchOutline outline;
  if (request.sketch) {
    auto recognised = garment::recogniseSketch(*request.sketch, *dressing.form);
    if (!recognised) return fail(recognised.error().context("strokes"));
    outline = std::move(*recognised);
  } else {
    // The outline it was last fitted from, which its garment.json keeps across restarts.
    auto stored = fitted(dressing, row);
    if (!stored) return fail(stored.error());
    if (!(*stored)->sketch)
      return fail(ErrorCode::Corrupt, "garment " + row.id + ": its garment.json has no sketch outline");
    outline = *(*stored)->sketch;
  }
  for (std::size_t i = 0; i < request.moves.size(); ++i) {
    if (Status s = garment::moveControlPoint(outline, request.moves[i]); !s)
      return fail(s.error().context(fmt::format("moves[{}]", i)));
  }
  if (request.tension) {
    if (Status s = checkTension(*request.tension); !s) return fail(s.error());
    outline.tension = *request.tension;
  }
  const garment::Parameters stored = parametersFromRow(row);
  const auto kept = stored.find("density");
  const float density = request.density.value_or(kept == stored.end() ? kDefaultSketchDensity : kept->second);
  if (Status s = checkDensity(density); !s) return fail(s.error());
  garment::Parameters parameters{{"tension", outline.tension}, {"density", density}};
  return Cut{nullptr, std::move(parameters), std::move(outline)};
}

Result<GarmentService::Cut> GarmentService::cutOf(Dressing& dressing, const GarmentRow& row,
                                                  const GarmentRequest& request) {
  if (row.sketched()) return sketchCut(dressing, row, request);
  return patternCut(dressing, row, parametersFromRow(row), request);
}

Result<const garment::Garment*> GarmentService::underOf(Dressing& dressing, const GarmentRow& row) {
  if (row.over.empty()) return nullptr;
  auto overRow = store_.findGarment(row.scanId, row.over);
  if (!overRow) return fail(overRow.error());
  if (!*overRow) return fail(ErrorCode::InvalidInput, "over: scan " + row.scanId + " has no garment " + row.over);
  return fitted(dressing, **overRow);
}

Status GarmentService::fitAndStore(Dressing& dressing, GarmentRow& row, const Cut& cut, bool isNew) {
  auto under = underOf(dressing, row);
  if (!under) return fail(under.error());
  auto fit = cut.outline ? garment::fitSketch(*dressing.form, *cut.outline, int(cut.parameters.at("density")), *under)
                         : garment::fitGarment(*dressing.form, *cut.spec, cut.parameters, *under);
  if (!fit) return fail(fit.error().context(cut.outline ? "sketch" : row.pattern));
  GarmentRow next = row;
  next.pattern = fit->garment.name;  // a sketched garment's is its category's ("sketched_skirt")
  next.parameters = parametersToJson(cut.parameters).dump();
  next.sketch = cut.outline ? garment::sketchOutlineToJson(*cut.outline) : "";
  return storeRevision(dressing, row, std::move(next), std::move(fit->garment), isNew);
}

Status GarmentService::storeRevision(Dressing& dressing, GarmentRow& row, GarmentRow next, garment::Garment garment,
                                     bool isNew) {
  if (const auto chosen = linearColour(next.colour)) garment.colour = *chosen;  // else the pattern's own, as fitted
  auto glb = sceneToGlb({{garmentSceneMesh(garment)}});
  if (!glb) return fail(glb.error());
  next.updatedAtMs = unixMillisecondsNow();
  if (!isNew) ++next.revision;
  auto work = store_.workFolder();
  if (!work) return fail(work.error());
  const fs::path staged = work->path() / store_.garmentFolder(next).filename();
  {
    // The revision's folder is made whole in plain in a work folder (RAM); the store seals it into
    // the scan's folder with its row, or refuses it once the scan's deletion has begun (its work
    // folder removes it).
    auto staging = StagingDirectory::create(staged);
    if (!staging) return fail(staging.error());
    const garment::GarmentRecord record{"scan " + row.scanId,
                                        row.over.empty() ? std::nullopt : std::optional(row.over)};
    if (Status s = garment::writeGarmentFiles(garment, record, staging->path()); !s) return s;
    if (Status s = writeFile(staging->path() / "garment.glb", std::as_bytes(std::span(*glb))); !s) return s;
    if (Status s = staging->commit(); !s) return s;
  }
  if (Status s = store_.commitGarment(next, staged, isNew ? std::nullopt : std::optional(row)); !s) return s;
  dressing.garments[row.id] = std::move(garment);
  row = next;
  events_.publish("garment",
                  {{"scan", row.scanId},
                   {"id", row.id},
                   {"pattern", row.pattern},
                   {"revision", row.revision},
                   {"change", isNew ? "created" : "updated"}},
                  row.scanId);
  return {};
}

Result<nlohmann::json> GarmentService::library(const std::optional<std::string>& scanId) {
  std::lock_guard lock(mutex_);
  garment::BodyLevels levels = genericBodyLevels();
  if (scanId) {
    auto d = dressing(*scanId);
    if (!d) return fail(d.error());
    levels = (*d)->form->levels();
  }
  nlohmann::json garments = nlohmann::json::array();
  for (const garment::GarmentSpec& g : garment::garmentLibrary()) {
    nlohmann::json parameters = nlohmann::json::array();
    for (const garment::ParameterSpec& p : garment::garmentParameters(g, levels))
      parameters.push_back({{"name", p.name},
                            {"kind", kindName(p.kind)},
                            {"unit", p.unit},
                            {"description", p.description},
                            {"default", p.value},
                            {"min", p.min},
                            {"max", p.max}});
    garments.push_back(
        {{"name", g.name}, {"description", g.description}, {"colour", g.colour}, {"parameters", parameters}});
  }
  return nlohmann::json{{"body", scanId ? nlohmann::json(*scanId) : nlohmann::json("generic")}, {"garments", garments}};
}

Result<GarmentRow> GarmentService::create(const std::string& scanId, const GarmentRequest& request) {
  std::lock_guard lock(mutex_);
  auto d = dressing(scanId);
  if (!d) return fail(d.error());
  if (Status s = checkColour(request.colour); !s) return fail(s.error());
  GarmentRow row{
      randomHex(kGarmentIdBytes), scanId, request.pattern, "{}", request.over, 1, unixMillisecondsNow(), 0, "",
      request.colour.value_or("")};
  auto cut = request.sketch ? sketchCut(**d, row, request) : patternCut(**d, row, {}, request);
  if (!cut) return fail(cut.error());
  if (Status s = fitAndStore(**d, row, *cut, true); !s) return fail(s.error());
  return row;
}

Result<std::vector<GarmentRow>> GarmentService::update(const std::string& scanId, const std::string& id,
                                                       const GarmentRequest& request) {
  std::lock_guard lock(mutex_);
  auto d = dressing(scanId);
  if (!d) return fail(d.error());
  auto row = store_.findGarment(scanId, id);
  if (!row) return fail(row.error());
  if (!*row) return fail(ErrorCode::NotFound, "scan " + scanId + " has no garment " + id);
  GarmentRow changed = **row;
  if (Status s = checkColour(request.colour); !s) return fail(s.error());
  if (!request.pattern.empty() && request.pattern != changed.pattern)
    return fail(ErrorCode::InvalidInput,
                "pattern: garment " + id + " is a " + changed.pattern + "; a new pattern is a new garment");
  if (!request.over.empty() && request.over != changed.over)
    return fail(ErrorCode::InvalidInput, "over: a garment's layer is set when it is made");
  // A new colour alone: the garment as it is, stored again in it; nothing needs fitting again.
  if (request.onlyColour() && !request.colour->empty()) {
    auto current = fitted(**d, changed);
    if (!current) return fail(current.error());
    GarmentRow next = changed;
    next.colour = *request.colour;
    if (Status s = storeRevision(**d, changed, std::move(next), **current, false); !s) return fail(s.error());
    return std::vector<GarmentRow>{changed};
  }
  if (request.colour) changed.colour = *request.colour;  // the refit below stores it
  auto cut = cutOf(**d, changed, request);
  if (!cut) return fail(cut.error());
  if (Status s = fitAndStore(**d, changed, *cut, false); !s) return fail(s.error());

  // Up the layers: every garment worn over a refitted one is fitted again over it.
  std::vector<GarmentRow> refitted{changed};
  auto all = store_.listGarments(scanId);
  if (!all) return fail(all.error());
  for (std::deque<std::string> beneath{id}; !beneath.empty(); beneath.pop_front())
    for (GarmentRow& above : *all)
      if (above.over == beneath.front()) {
        auto aboveCut = cutOf(**d, above, {});
        if (!aboveCut) return fail(aboveCut.error().context("garment " + above.id));
        if (Status s = fitAndStore(**d, above, *aboveCut, false); !s)
          return fail(s.error().context("garment " + above.id + ", worn over " + beneath.front()));
        refitted.push_back(above);
        beneath.push_back(above.id);
      }
  return refitted;
}

Result<GarmentRow> GarmentService::find(const std::string& scanId, const std::string& id) {
  auto scan = store_.findScan(scanId);
  if (!scan) return fail(scan.error());
  if (!*scan) return fail(ErrorCode::NotFound, "no scan " + scanId);
  auto row = store_.findGarment(scanId, id);
  if (!row) return fail(row.error());
  if (!*row) return fail(ErrorCode::NotFound, "scan " + scanId + " has no garment " + id);
  return **row;
}

Result<std::vector<GarmentRow>> GarmentService::list(const std::string& scanId) {
  auto scan = store_.findScan(scanId);
  if (!scan) return fail(scan.error());
  if (!*scan) return fail(ErrorCode::NotFound, "no scan " + scanId);
  return store_.listGarments(scanId);
}

Status GarmentService::remove(const std::string& scanId, const std::string& id) {
  std::lock_guard lock(mutex_);
  auto row = find(scanId, id);
  if (!row) return fail(row.error());
  auto all = store_.listGarments(scanId);
  if (!all) return fail(all.error());
  for (const GarmentRow& above : *all)
    if (above.over == id)
      return fail(ErrorCode::InvalidState,
                  "garment " + above.id + " (" + above.pattern + ") is worn over garment " + id + ": remove it first");
  // The row first: a crash after it leaves a folder of no garment, which the next start removes.
  if (Status s = store_.deleteGarment(scanId, id); !s) return s;
  std::error_code ec;
  fs::remove_all(store_.garmentFolder(*row), ec);
  {
    std::lock_guard kept(keptMutex_);
    if (auto found = dressings_.find(scanId); found != dressings_.end()) found->second->garments.erase(id);
  }
  events_.publish("garment", {{"scan", scanId}, {"id", id}, {"pattern", row->pattern}, {"change", "deleted"}}, scanId);
  return {};
}

Result<std::string> GarmentService::garmentGlb(const std::string& scanId, const std::string& id) {
  std::lock_guard lock(mutex_);
  auto row = find(scanId, id);
  if (!row) return fail(row.error());
  return store_.readScanFile(scanId, Store::garmentPath(*row) / "garment.glb");
}

Result<Scene> GarmentService::sceneOf(Dressing& dressing, const std::string& scanId) {
  auto rows = store_.listGarments(scanId);
  if (!rows) return fail(rows.error());
  Scene scene{{bodySceneMesh(dressing.body.surface)}};
  for (const GarmentRow& row : *rows) {
    auto garment = fitted(dressing, row);
    if (!garment) return fail(garment.error());
    scene.meshes.push_back(garmentSceneMesh(**garment));
  }
  return scene;
}

Result<std::string> GarmentService::sceneGlb(const std::string& scanId) {
  std::lock_guard lock(mutex_);
  auto d = dressing(scanId);
  if (!d) return fail(d.error());
  auto scene = sceneOf(**d, scanId);
  if (!scene) return fail(scene.error());
  return sceneToGlb(*scene);
}

Result<SceneObj> GarmentService::sceneObj(const std::string& scanId, const std::string& mtlFileName) {
  std::lock_guard lock(mutex_);
  auto d = dressing(scanId);
  if (!d) return fail(d.error());
  auto scene = sceneOf(**d, scanId);
  if (!scene) return fail(scene.error());
  return sceneToObj(*scene, mtlFileName);
}

void GarmentService::forget(const std::string& scanId) {
  std::lock_guard kept(keptMutex_);
  dressings_.erase(scanId);
  std::erase(recent_, scanId);
}

}  // namespace scanstation::server
