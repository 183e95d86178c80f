#include "scanstation/garment/sketch_strokes.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <nlohmann/json.hpp>

#include "scanstation/common/json_fields.hpp"

namespace scanstation::garment {

namespace {

constexpr std::string_view formatName = "scanstation-strokes";
constexpr std::array<std::string_view, 4> categoryNames = {"coat", "skirt", "dress", "top"};


Error at(const std::string& path, const std::string& what) { return Error{ErrorCode::InvalidInput, path + ": " + what}; }

// The caller names the point in the error: its path is built only when something is wrong.
Result<body::Point2> readPoint(const nlohmann::json& value) {
  if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number() ||
      !std::isfinite(value[0].get<double>()) || !std::isfinite(value[1].get<double>()))
    return fail(ErrorCode::InvalidInput, "must be a pair of finite numbers [x, y]");
  const double x = value[0].get<double>(), y = value[1].get<double>();
  if (std::abs(x) > maxSketchCoordinateMm || std::abs(y) > maxSketchCoordinateMm)
    return fail(ErrorCode::InvalidInput, fmt::format("[{}, {}] is beyond ±{} mm", x, y, maxSketchCoordinateMm));
  return body::Point2(float(x), float(y));
}

// An optional per-point array ("t" or "pressure"): empty when absent, else one number per point,
// finite as a float (a time of 1e300 ms would read back as infinity).
Result<std::vector<float>> readPerPoint(const JsonFields& fields, const std::string& key, std::size_t pointCount) {
  if (!fields.has(key)) return std::vector<float>{};
  auto items = fields.array(key);
  if (!items) return fail(items.error());
  const std::string path = fields.pathOf(key);
  if (items->size() != pointCount) return fail(at(path, fmt::format("has {} values for {} points (one per point)", items->size(), pointCount)));
  std::vector<float> values;
  values.reserve(items->size());
  for (std::size_t i = 0; i < items->size(); ++i) {
    const nlohmann::json& item = *(*items)[i];
    if (!item.is_number() || !(std::abs(item.get<double>()) <= double(std::numeric_limits<float>::max())))
      return fail(at(fmt::format("{}[{}]", path, i), "must be a finite number"));
    values.push_back(float(item.get<double>()));
  }
  return values;
}

Result<Stroke> readStroke(const nlohmann::json& value, const std::string& path, std::size_t pointsBefore) {
  auto fields = JsonFields::of(value, path);
  if (!fields) return fail(fields.error());
  auto points = fields->array("points");
  if (!points) return fail(points.error());
  if (points->empty()) return fail(at(fields->pathOf("points"), "a stroke needs at least one point"));
  if (points->size() > maxSketchPoints - pointsBefore)
    return fail(at(fields->pathOf("points"), fmt::format("takes the sketch past its limit of {} points", maxSketchPoints)));
  Stroke stroke;
  stroke.points.reserve(points->size());
  for (std::size_t i = 0; i < points->size(); ++i) {
    auto p = readPoint(*(*points)[i]);
    if (!p) return fail(p.error().context(fmt::format("{}[{}]", fields->pathOf("points"), i)));
    stroke.points.push_back(*p);
  }
  auto times = readPerPoint(*fields, "t", points->size());
  if (!times) return fail(times.error());
  for (std::size_t i = 1; i < times->size(); ++i)
    if ((*times)[i] < (*times)[i - 1])
      return fail(at(fmt::format("{}[{}]", fields->pathOf("t"), i),
                     fmt::format("{} ms is before the point before it ({} ms): times must not decrease", (*times)[i], (*times)[i - 1])));
  stroke.times = std::move(*times);
  auto pressures = readPerPoint(*fields, "pressure", points->size());
  if (!pressures) return fail(pressures.error());
  for (std::size_t i = 0; i < pressures->size(); ++i)
    if ((*pressures)[i] < 0 || (*pressures)[i] > 1)
      return fail(at(fmt::format("{}[{}]", fields->pathOf("pressure"), i), fmt::format("{} is outside [0, 1]", (*pressures)[i])));
  stroke.pressures = std::move(*pressures);
  return stroke;
}

// A float as the shortest decimal that reads back to it. The reader goes through double
// (nlohmann) before float, so that path is checked; where the two roundings disagree (a decimal
// next to a midpoint between floats) the float's exact value is written instead.
std::string floatText(float value) {
  if (value == 0 && std::signbit(value)) return "-0.0";  // nlohmann reads "-0" as the integer 0, losing the sign
  std::array<char, 32> buffer;
  const auto shortest = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value).ptr;
  double back = 0;
  std::from_chars(buffer.data(), shortest, back);
  if (float(back) == value) return std::string(buffer.data(), shortest);
  return fmt::format("{}", double(value));
}

void appendList(std::string& out, const std::vector<float>& values) {
  out += '[';
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + floatText(values[i]);
  out += ']';
}

}  // namespace

std::string_view categoryName(SketchCategory category) { return categoryNames[std::size_t(category)]; }

Result<SketchCategory> categoryFromName(std::string_view name) {
  for (std::size_t i = 0; i < categoryNames.size(); ++i)
    if (categoryNames[i] == name) return SketchCategory(i);
  return fail(ErrorCode::InvalidInput, fmt::format("unknown sketch category \"{}\" (coat, skirt, dress or top)", name));
}

Result<Sketch> parseSketch(std::string_view text) {
  auto parsed = parseJson(text);
  if (!parsed) return fail(parsed.error());
  const nlohmann::json& doc = *parsed;
  auto fields = JsonFields::of(doc, "");
  if (!fields) return fail(fields.error());
  auto format = fields->string("format");
  if (!format) return fail(format.error());
  if (*format != formatName) return fail(at("format", fmt::format("\"{}\" is not {}", *format, formatName)));
  auto version = fields->integer("version", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  if (!version) return fail(version.error());
  if (*version != 1) return fail(ErrorCode::Unsupported, fmt::format("version: {} (this build reads version 1)", *version));
  auto categoryText = fields->string("category");
  if (!categoryText) return fail(categoryText.error());
  auto category = categoryFromName(*categoryText);
  if (!category) return fail(category.error().context("category"));
  auto strokes = fields->array("strokes");
  if (!strokes) return fail(strokes.error());
  if (strokes->size() > maxSketchStrokes)
    return fail(at("strokes", fmt::format("{} strokes, more than the limit of {}", strokes->size(), maxSketchStrokes)));
  Sketch sketch{*category, {}};
  sketch.strokes.reserve(strokes->size());
  std::size_t pointCount = 0;
  for (std::size_t i = 0; i < strokes->size(); ++i) {
    auto stroke = readStroke(*(*strokes)[i], fmt::format("strokes[{}]", i), pointCount);
    if (!stroke) return fail(stroke.error());
    pointCount += stroke->points.size();
    sketch.strokes.push_back(std::move(*stroke));
  }
  return sketch;
}

std::string sketchToJson(const Sketch& sketch) {
  std::string out = fmt::format("{{\"format\": \"{}\", \"version\": 1, \"category\": \"{}\",\n \"strokes\": [", formatName, categoryName(sketch.category));
  for (std::size_t s = 0; s < sketch.strokes.size(); ++s) {
    const Stroke& stroke = sketch.strokes[s];
    out += s ? ",\n  " : "\n  ";
    out += "{\"points\": [";
    for (std::size_t i = 0; i < stroke.points.size(); ++i)
      out += fmt::format("{}[{}, {}]", i ? ", " : "", floatText(stroke.points[i].x()), floatText(stroke.points[i].y()));
    out += ']';
    if (!stroke.times.empty()) {
      out += ", \"t\": ";
      appendList(out, stroke.times);
    }
    if (!stroke.pressures.empty()) {
      out += ", \"pressure\": ";
      appendList(out, stroke.pressures);
    }
    out += '}';
  }
  out += sketch.strokes.empty() ? "]}\n" : "\n ]}\n";
  return out;
}

}  // namespace scanstation::garment
