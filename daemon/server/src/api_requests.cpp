#include "scanstation/server/api_requests.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "scanstation/common/json_fields.hpp"

namespace scanstation::server {
namespace {

// The deepest nesting and the longest list or object of a JSON text, found in one pass over its
// characters, so that a hostile body is refused before any parser (or later re-serialisation,
// which recurses) walks it.
Status checkJsonShape(std::string_view text) {
  std::array<std::size_t, kMaxJsonDepth + 1> entries{};  // separators seen, per open container
  std::size_t depth = 0;
  bool inString = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        inString = false;
      continue;
    }
    switch (c) {
      case '"':
        inString = true;
        break;
      case '[':
      case '{':
        if (++depth > kMaxJsonDepth)
          return fail(ErrorCode::InvalidInput, "the body nests deeper than " + std::to_string(kMaxJsonDepth) +
                                                   " levels (at byte " + std::to_string(i) + ")");
        entries[depth] = 0;
        break;
      case ']':
      case '}':
        if (depth > 0) --depth;
        break;
      case ',':
        if (depth > 0 && ++entries[depth] >= kMaxJsonEntries)
          return fail(ErrorCode::InvalidInput, "a list or object in the body has more than " +
                                                   std::to_string(kMaxJsonEntries) + " entries (at byte " +
                                                   std::to_string(i) + ")");
        break;
      default:
        break;
    }
  }
  return {};
}

Result<nlohmann::json> objectBody(std::string_view text, const std::string& shape) {
  auto body = parseRequestJson(text);
  if (!body) return body;
  if (!body->is_object()) return fail(ErrorCode::InvalidInput, "the body must be a JSON object: " + shape);
  return body;
}

// [x, y], or nothing when it is not a pair of finite numbers (the caller says where it was).
std::optional<body::Point2> pointFromJson(const nlohmann::json& p) {
  const auto coordinate = [&](std::size_t i) {
    return p[i].is_number() && std::abs(p[i].get<double>()) <= double(std::numeric_limits<float>::max());
  };
  if (!p.is_array() || p.size() != 2 || !coordinate(0) || !coordinate(1)) return std::nullopt;
  return body::Point2(p[0].get<float>(), p[1].get<float>());
}

Result<std::vector<body::Point2>> strokeFromJson(const std::string& edge, const nlohmann::json& points) {
  const std::string what = "strokes." + edge + ": must be a list of points [x, y] (front view, mm)";
  if (!points.is_array() || points.empty()) return fail(ErrorCode::InvalidInput, what);
  std::vector<body::Point2> stroke;
  for (const nlohmann::json& p : points) {
    auto point = pointFromJson(p);
    if (!point) return fail(ErrorCode::InvalidInput, what);
    stroke.push_back(*point);
  }
  return stroke;
}

// A strokes document ("scanstation-strokes"), checked by the garment core, which names where in it a fault is.
Result<garment::Sketch> sketchFromJson(const nlohmann::json& document) {
  if (!document.is_object())
    return fail(ErrorCode::InvalidInput,
                "strokes: must be a strokes document {\"format\": \"scanstation-strokes\", \"version\": 1, ...}");
  auto sketch = garment::parseSketch(document.dump());
  // Whatever the core calls it (an unknown version is Unsupported), a document it refuses is a malformed request.
  if (!sketch) return fail(ErrorCode::InvalidInput, "strokes: " + sketch.error().message);
  return sketch;
}

// [{"curve": I, "point": K, "to": [x, y]}, ...]
Result<std::vector<ControlMove>> movesFromJson(const nlohmann::json& moves) {
  const std::string what = "must be a list of {\"curve\": INDEX, \"point\": INDEX, \"to\": [x, y]}";
  if (!moves.is_array()) return fail(ErrorCode::InvalidInput, "moves: " + what);
  std::vector<ControlMove> out;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const nlohmann::json& m = moves[i];
    const std::string where = "moves[" + std::to_string(i) + "]: ";
    if (!m.is_object() || m.size() != 3 || !m.contains("curve") || !m.contains("point") || !m.contains("to"))
      return fail(ErrorCode::InvalidInput, where + what);
    if (!m["curve"].is_number_unsigned() || !m["point"].is_number_unsigned())
      return fail(ErrorCode::InvalidInput, where + "curve and point must be indices (whole numbers from 0)");
    auto to = pointFromJson(m["to"]);
    if (!to) return fail(ErrorCode::InvalidInput, where + "to: must be a point [x, y] (front view, mm)");
    out.push_back({m["curve"].get<std::size_t>(), m["point"].get<std::size_t>(), *to});
  }
  return out;
}

Result<bool> flag(const nlohmann::json& value, const std::string& key) {
  if (!value.is_boolean()) return fail(ErrorCode::InvalidInput, key + ": must be true or false");
  return value.get<bool>();
}

}  // namespace

Result<nlohmann::json> parseRequestJson(std::string_view text) {
  if (auto ok = checkJsonShape(text); !ok) return fail(ok.error());
  auto parsed = parseJson(text);
  if (!parsed) return fail(parsed.error().context("the body"));
  return parsed;
}

Result<ScanStartBody> scanStartFromJson(std::string_view text) {
  auto body = objectBody(text, "{\"consent\": true, \"consent_version\": VERSION}");
  if (!body) return fail(body.error());
  ScanStartBody start;
  for (const auto& [key, value] : body->items()) {
    if (key == "consent") {
      auto given = flag(value, key);
      if (!given) return fail(given.error());
      start.consent = *given;
    } else if (key == "consent_version") {
      // Kept in the store and shown to staff: short, printable.
      const bool printable =
          value.is_string() && !value.get<std::string>().empty() && value.get<std::string>().size() <= 64 &&
          std::ranges::all_of(value.get<std::string>(), [](unsigned char c) { return c > 32 && c < 127; });
      if (!printable)
        return fail(ErrorCode::InvalidInput,
                    "consent_version: must be the consent text's version (1 to 64 printable characters, no spaces)");
      start.consentVersion = value.get<std::string>();
    } else if (key == "field_recording") {
      auto given = flag(value, key);
      if (!given) return fail(given.error());
      start.fieldRecording = *given;
    } else {
      return fail(ErrorCode::InvalidInput,
                  "unknown field '" + key + "' (a scan takes consent, consent_version, field_recording)");
    }
  }
  if (start.consent && start.consentVersion.empty())
    return fail(ErrorCode::InvalidInput,
                "consent_version: required: the version of the consent text the customer agreed to");
  return start;
}

Result<TestScanBody> testScanFromJson(std::string_view text) {
  TestScanBody test;
  if (text.empty()) return test;
  auto body = objectBody(text, "{\"keep_frames\": BOOL}");
  if (!body) return fail(body.error());
  for (const auto& [key, value] : body->items()) {
    if (key != "keep_frames")
      return fail(ErrorCode::InvalidInput, "unknown field '" + key + "' (a test scan takes keep_frames)");
    auto keep = flag(value, key);
    if (!keep) return fail(keep.error());
    test.keepFrames = *keep;
  }
  return test;
}

// {"pattern": NAME, "params": {NAME: NUMBER}, "strokes": {EDGE: [[x, y], ...]}, "over": GID} for a
// pattern garment; {"strokes": DOCUMENT, "moves": [...], "tension": T, "density": D, "over": GID}
// for a sketched one; "colour": "#rrggbb" or null for either. Each field optional here (the handler
// and the service say which they need).
Result<GarmentRequest> garmentRequestFromJson(std::string_view text, GarmentBody kind) {
  auto parsed = objectBody(text, "{\"pattern\": NAME, \"params\": {...}} or {\"strokes\": {...}}");
  if (!parsed) return fail(parsed.error());
  const nlohmann::json& body = *parsed;
  const bool sketchDocument = kind == GarmentBody::New && !body.contains("pattern");
  GarmentRequest request;
  for (const auto& [key, value] : body.items()) {
    if (key == "pattern" || key == "over") {
      if (!value.is_string()) return fail(ErrorCode::InvalidInput, key + ": must be a string");
      (key == "pattern" ? request.pattern : request.over) = value.get<std::string>();
    } else if (key == "params") {
      if (!value.is_object()) return fail(ErrorCode::InvalidInput, "params: must be an object of numbers");
      for (const auto& [name, number] : value.items()) {
        if (!number.is_number()) return fail(ErrorCode::InvalidInput, "params." + name + ": must be a number");
        request.parameters[name] = number.get<float>();
      }
    } else if (key == "strokes" && sketchDocument) {
      auto sketch = sketchFromJson(value);
      if (!sketch) return fail(sketch.error());
      request.sketch = std::move(*sketch);
    } else if (key == "strokes") {
      if (!value.is_object()) return fail(ErrorCode::InvalidInput, "strokes: must be an object, edge -> points");
      for (const auto& [edge, points] : value.items()) {
        auto stroke = strokeFromJson(edge, points);
        if (!stroke) return fail(stroke.error());
        request.strokes[edge] = std::move(*stroke);
      }
    } else if (key == "moves") {
      auto moves = movesFromJson(value);
      if (!moves) return fail(moves.error());
      request.moves = std::move(*moves);
    } else if (key == "colour") {
      // A colour of its own, or null: its pattern's own again.
      if (!value.is_null() && !(value.is_string() && linearColour(value.get<std::string>())))
        return fail(ErrorCode::InvalidInput,
                    "colour: must be \"#rrggbb\" (sRGB, as CSS writes it) or null (the pattern's own)");
      request.colour = value.is_null() ? "" : value.get<std::string>();
    } else if (key == "tension" || key == "density") {
      if (!value.is_number()) return fail(ErrorCode::InvalidInput, key + ": must be a number");
      (key == "tension" ? request.tension : request.density) = value.get<float>();
    } else {
      return fail(ErrorCode::InvalidInput, "unknown field '" + key +
                                               "' (a garment takes pattern, params, strokes, over, colour; a sketched "
                                               "one strokes, moves, tension, density, over, colour)");
    }
  }
  return request;
}

}  // namespace scanstation::server
