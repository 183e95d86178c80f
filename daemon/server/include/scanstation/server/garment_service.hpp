#pragma once
// A ready scan's garments: made from the library on the scan's body (changed by new parameters
// or length strokes: a drag on the touch screen) or from a sketch's strokes (changed by moving the
// control points of its outline's splines), exported with the body as a scene, removed. Each
// garment's files are written whole (a new revision's folder in a work folder, moved into the
// scan's folder with its row by the store, then the old folder goes), and every change is
// published as a "garment" event. A fit that ends after its scan's deletion began stores
// nothing: it fails with NotFound.
//
// The body's dress form (its surface, sections and distance field) is read once per scan and
// kept, with the garments fitted on it, so that a change costs only the fit. A garment worn over
// a changed one is fitted again over it, and so on up the layers.
//
// Threads: called from the HTTP threads; one fit at a time (the fits use every core). forget
// never waits for a fit: a fit keeps the dressing it works on, which goes when it ends.

#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/body/section.hpp"
#include "scanstation/garment/garment_library.hpp"
#include "scanstation/garment/pattern.hpp"
#include "scanstation/garment/sketch_outline.hpp"
#include "scanstation/garment/sketch_strokes.hpp"
#include "scanstation/io/scene_export.hpp"
#include "scanstation/server/event_bus.hpp"
#include "scanstation/server/store.hpp"

namespace scanstation::server {

using ControlMove = garment::ControlPointMove;

// What a client asks of a garment. A pattern garment: the pattern (when making it), parameter
// values, and length strokes (edge name -> front-view polyline, body millimetres), which set their
// edges' heights. A sketched garment: its strokes (when making it), control points moved, and its
// tension (0 to 1) and density (0 to 3 levels of subdivision). Either: its colour.
struct GarmentRequest {
  std::string pattern;
  garment::Parameters parameters;
  std::map<std::string, std::vector<body::Point2>> strokes;
  std::optional<garment::Sketch> sketch;
  std::vector<ControlMove> moves;
  std::optional<float> tension;
  std::optional<float> density;
  std::string over;  // the garment it is worn over; empty: on the body
  // "#rrggbb" (sRGB, as CSS writes it), or empty for its pattern's own; none: as it was.
  std::optional<std::string> colour;

  // A change of colour and nothing else: the garment needs no refitting.
  bool onlyColour() const {
    return colour && pattern.empty() && parameters.empty() && strokes.empty() && !sketch && moves.empty() && !tension &&
           !density && over.empty();
  }
};

// "#rrggbb" as linear RGBA (opaque), what a garment's colour is; nothing for any other text.
std::optional<std::array<float, 4>> linearColour(std::string_view css);

class GarmentService {
 public:
  GarmentService(Store& store, EventBus& events);
  ~GarmentService();

  // The library, each garment's parameters on the scan's body (or on an average figure).
  Result<nlohmann::json> library(const std::optional<std::string>& scanId);

  // A pattern garment when the request names a pattern, else a sketched one from its sketch.
  // Errors: NotFound (the scan, or a garment of it), InvalidState (the scan has no body yet;
  // a garment that another is worn over cannot go), InvalidInput (an unknown pattern or
  // parameter, a value out of range, a stroke that misses the body, `over` naming no garment, a
  // sketch with no side of the trunk, a move of a control point that does not exist),
  // Unsupported (a change of the other kind of garment: moves of a pattern garment's, parameters
  // or strokes of a sketched one's).
  Result<GarmentRow> create(const std::string& scanId, const GarmentRequest& request);
  // Only parameters and strokes, or moves, tension and density change; returns the garment and
  // every one refitted over it.
  Result<std::vector<GarmentRow>> update(const std::string& scanId, const std::string& id,
                                         const GarmentRequest& request);
  Result<GarmentRow> find(const std::string& scanId, const std::string& id);
  Result<std::vector<GarmentRow>> list(const std::string& scanId);
  Status remove(const std::string& scanId, const std::string& id);
  Result<std::string> garmentGlb(const std::string& scanId, const std::string& id);
  // The body and every garment of the scan.
  Result<std::string> sceneGlb(const std::string& scanId);
  Result<SceneObj> sceneObj(const std::string& scanId, const std::string& mtlFileName);

  // Drops what is kept of a scan (it was deleted: ScanService calls it).
  void forget(const std::string& scanId);

  struct Dressing;

 private:
  // The scan's kept dressing, read and kept when there is none and the scan is still there.
  Result<std::shared_ptr<Dressing>> dressing(const std::string& scanId);
  // The body and the scan's garments; refers to `dressing`, which the caller keeps (and the lock held) while it is
  // used.
  Result<Scene> sceneOf(Dressing& dressing, const std::string& scanId);
  Result<const garment::Garment*> fitted(Dressing& dressing, const GarmentRow& row);
  // What a garment is fitted from: a library pattern's parameters, or a sketch's outline and density.
  struct Cut {
    const garment::GarmentSpec* spec = nullptr;  // a library pattern's
    garment::Parameters parameters;
    std::optional<garment::SketchOutline> outline;
  };
  Result<Cut> patternCut(const Dressing& dressing, const GarmentRow& row, garment::Parameters base,
                         const GarmentRequest& request) const;
  Result<Cut> sketchCut(Dressing& dressing, const GarmentRow& row, const GarmentRequest& request);
  // The garment's cut as stored (its row's parameters; a sketch's outline from its garment.json), changed by the
  // request.
  Result<Cut> cutOf(Dressing& dressing, const GarmentRow& row, const GarmentRequest& request);
  Result<const garment::Garment*> underOf(Dressing& dressing,
                                          const GarmentRow& row);  // the garment it is worn over, or null
  Status fitAndStore(Dressing& dressing, GarmentRow& row, const Cut& cut, bool isNew);
  // The garment as `next` (its row's new revision) describes it, in next's colour, written whole,
  // then its row.
  Status storeRevision(Dressing& dressing, GarmentRow& row, GarmentRow next, garment::Garment garment, bool isNew);

  Store& store_;
  EventBus& events_;
  std::mutex mutex_;      // the work: fits, exports, a dressing's garments
  std::mutex keptMutex_;  // dressings_ and recent_ only, never held for long
  std::map<std::string, std::shared_ptr<Dressing>> dressings_;
  std::vector<std::string> recent_;  // the dressings' scans, least recently used first
};

// The garment as the API shows it; a sketched one with its outline ("sketch").
nlohmann::json garmentToJson(const GarmentRow& garment);

}  // namespace scanstation::server
