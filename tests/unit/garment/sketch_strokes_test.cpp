// The strokes document read, written back and read again, and the malformed documents it must
// refuse, each with an error that says where in the document the fault is.

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "scanstation/garment/sketch_strokes.hpp"

namespace scanstation::garment {
namespace {

const std::string validText = R"({"format": "scanstation-strokes", "version": 1, "category": "skirt",
 "strokes": [{"points": [[0, 0], [10.5, 5], [20, 8]], "t": [0, 16, 33], "pressure": [0.5, 0.6, 1]},
             {"points": [[-5, 100], [5, 101]]}]})";

// The valid document with one piece of it replaced.
std::string replaced(const std::string& from, const std::string& to) {
  std::string text = validText;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

// A document whose strokes hold `perStroke` points each (two-digit coordinates, no t or pressure).
std::string documentOfPoints(const std::vector<std::size_t>& perStroke) {
  std::string text = R"({"format": "scanstation-strokes", "version": 1, "category": "top", "strokes": [)";
  for (std::size_t s = 0; s < perStroke.size(); ++s) {
    text += s ? ", {\"points\": [" : "{\"points\": [";
    for (std::size_t i = 0; i < perStroke[s]; ++i) text += i ? ", [1, 2]" : "[1, 2]";
    text += "]}";
  }
  return text + "]}";
}

void expectRefused(const std::string& text, const std::string& messageStart, ErrorCode code = ErrorCode::InvalidInput) {
  const auto sketch = parseSketch(text);
  ASSERT_FALSE(sketch) << "accepted: " << text.substr(0, 200);
  EXPECT_EQ(sketch.error().code, code) << sketch.error().message;
  EXPECT_TRUE(sketch.error().message.starts_with(messageStart)) << "got: " << sketch.error().message << "\nwanted: " << messageStart;
}

TEST(SketchStrokes, ReadsAValidDocument) {
  const auto sketch = parseSketch(validText);
  ASSERT_TRUE(sketch) << sketch.error().message;
  EXPECT_EQ(sketch->category, SketchCategory::Skirt);
  ASSERT_EQ(sketch->strokes.size(), 2u);
  const Stroke& first = sketch->strokes[0];
  ASSERT_EQ(first.points.size(), 3u);
  EXPECT_EQ(first.points[1], body::Point2(10.5f, 5));
  EXPECT_EQ(first.times, (std::vector<float>{0, 16, 33}));
  EXPECT_EQ(first.pressures, (std::vector<float>{0.5f, 0.6f, 1}));
  EXPECT_TRUE(sketch->strokes[1].times.empty());
  EXPECT_TRUE(sketch->strokes[1].pressures.empty());
}

TEST(SketchStrokes, CategoryNames) {
  for (SketchCategory c : {SketchCategory::Coat, SketchCategory::Skirt, SketchCategory::Dress, SketchCategory::Top}) {
    const auto back = categoryFromName(categoryName(c));
    ASSERT_TRUE(back) << categoryName(c);
    EXPECT_EQ(*back, c);
  }
  EXPECT_EQ(categoryName(SketchCategory::Coat), "coat");
  const auto unknown = categoryFromName("Skirt");  // names are lower case
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().message, "unknown sketch category \"Skirt\" (coat, skirt, dress or top)");
}

TEST(SketchStrokes, RoundTripsEveryFloatExactly) {
  std::mt19937 random(7);
  std::uniform_real_distribution<float> coordinate(-maxSketchCoordinateMm, maxSketchCoordinateMm), unit(0, 1), step(0, 40);
  Sketch sketch{SketchCategory::Dress, {}};
  for (std::size_t s = 0; s < 5; ++s) {
    Stroke stroke;
    float t = 1000 * unit(random);
    for (std::size_t i = 0; i < 200; ++i) {
      stroke.points.emplace_back(coordinate(random), coordinate(random) * unit(random) * 1e-3f);  // tiny values too
      if (s % 2 == 0) stroke.times.push_back(t += step(random));
      if (s != 1) stroke.pressures.push_back(unit(random));
    }
    sketch.strokes.push_back(std::move(stroke));
  }
  sketch.strokes.push_back(Stroke{{{0.1f, -0.0f}}, {}, {}});  // a dot; a value with no short binary form, and a signed zero
  sketch.strokes.back().points.emplace_back(maxSketchCoordinateMm, -maxSketchCoordinateMm);

  const std::string text = sketchToJson(sketch);
  const auto back = parseSketch(text);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->category, sketch.category);
  ASSERT_EQ(back->strokes.size(), sketch.strokes.size());
  for (std::size_t s = 0; s < sketch.strokes.size(); ++s) {
    EXPECT_EQ(back->strokes[s].points, sketch.strokes[s].points) << "stroke " << s;  // == cannot tell -0 from 0: the rewrite below does
    EXPECT_EQ(back->strokes[s].times, sketch.strokes[s].times) << "stroke " << s;
    EXPECT_EQ(back->strokes[s].pressures, sketch.strokes[s].pressures) << "stroke " << s;
  }
  EXPECT_EQ(sketchToJson(*back), text);
  EXPECT_NE(text.find("[0.1, "), std::string::npos) << "floats are written in their shortest form";
}

TEST(SketchStrokes, AnEmptySketchRoundTrips) {
  const auto back = parseSketch(sketchToJson(Sketch{}));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->category, SketchCategory::Top);
  EXPECT_TRUE(back->strokes.empty());
}

TEST(SketchStrokes, RefusesWhatIsNotJson) {
  expectRefused(validText.substr(0, 60), "not valid JSON at byte 61: ");
  // The offset is nlohmann's count of bytes read: up to the offending character, or the end of the offending number.
  const std::string withNan = replaced("[10.5, 5]", "[NaN, 5]");
  expectRefused(withNan, "not valid JSON at byte " + std::to_string(withNan.find("NaN") + 1) + ": ");
  // nlohmann refuses a number too large for a double while parsing, so there is no infinity to check for later.
  const std::string withHuge = replaced("[10.5, 5]", "[1e999, 5]");
  expectRefused(withHuge, "not valid JSON at byte " + std::to_string(withHuge.find("1e999") + 5) + ": number overflow parsing '1e999'");
  expectRefused("", "not valid JSON at byte 1: ");
}

TEST(SketchStrokes, RefusesAWrongHead) {
  expectRefused("[1, 2]", "document: must be an object");
  expectRefused(replaced(R"("format": "scanstation-strokes", )", ""), "format: missing");
  expectRefused(replaced("scanstation-strokes", "scanstation-garment"), "format: \"scanstation-garment\" is not scanstation-strokes");
  expectRefused(replaced(R"("version": 1)", R"("version": 2)"), "version: 2 (this build reads version 1)", ErrorCode::Unsupported);
  expectRefused(replaced(R"("version": 1)", R"("version": 0)"), "version: 0 (this build reads version 1)", ErrorCode::Unsupported);
  expectRefused(replaced(R"("version": 1)", R"("version": "1")"), "version: must be a whole number");
  expectRefused(replaced(R"("category": "skirt",)", ""), "category: missing");
  expectRefused(replaced(R"("category": "skirt")", R"("category": "hat")"), "category: unknown sketch category \"hat\" (coat, skirt, dress or top)");
  expectRefused(replaced(R"("category": "skirt")", R"("category": 3)"), "category: must be a string");
  expectRefused(R"({"format": "scanstation-strokes", "version": 1, "category": "top"})", "strokes: missing");
  expectRefused(R"({"format": "scanstation-strokes", "version": 1, "category": "top", "strokes": {}})", "strokes: must be an array");
}

TEST(SketchStrokes, RefusesBadStrokesNamingThem) {
  expectRefused(replaced(R"({"points": [[-5, 100], [5, 101]]})", "7"), "strokes[1]: must be an object");
  expectRefused(replaced(R"({"points": [[-5, 100], [5, 101]]})", R"({"point": [[-5, 100]]})"), "strokes[1].points: missing");
  expectRefused(replaced(R"([[-5, 100], [5, 101]])", "[]"), "strokes[1].points: a stroke needs at least one point");
  expectRefused(replaced("[5, 101]", "[5]"), "strokes[1].points[1]: must be a pair of finite numbers [x, y]");
  expectRefused(replaced("[5, 101]", "[5, 101, 0]"), "strokes[1].points[1]: must be a pair of finite numbers");
  expectRefused(replaced("[5, 101]", R"(["5", 101])"), "strokes[1].points[1]: must be a pair of finite numbers");
  expectRefused(replaced("[5, 101]", "5"), "strokes[1].points[1]: must be a pair of finite numbers");
  expectRefused(replaced("[-5, 100]", "[-5, 10000.5]"), "strokes[1].points[0]: [-5, 10000.5] is beyond ±10000 mm");
  expectRefused(replaced("[-5, 100]", "[-10001, 100]"), "strokes[1].points[0]: [-10001, 100] is beyond ±10000 mm");
}

TEST(SketchStrokes, RefusesBadTimesAndPressures) {
  expectRefused(replaced("[0, 16, 33]", "[0, 16]"), "strokes[0].t: has 2 values for 3 points (one per point)");
  expectRefused(replaced("[0, 16, 33]", "[0, 16, 33, 50]"), "strokes[0].t: has 4 values for 3 points");
  expectRefused(replaced("[0, 16, 33]", "[0, 16, 15]"), "strokes[0].t[2]: 15 ms is before the point before it (16 ms)");
  expectRefused(replaced("[0, 16, 33]", "[0, null, 33]"), "strokes[0].t[1]: must be a finite number");
  expectRefused(replaced("[0, 16, 33]", "16"), "strokes[0].t: must be an array");
  expectRefused(replaced("[0.5, 0.6, 1]", "[0.5, 1.5, 1]"), "strokes[0].pressure[1]: 1.5 is outside [0, 1]");
  expectRefused(replaced("[0.5, 0.6, 1]", "[-0.25, 0.6, 1]"), "strokes[0].pressure[0]: -0.25 is outside [0, 1]");
  expectRefused(replaced("[0.5, 0.6, 1]", "[0.5]"), "strokes[0].pressure: has 1 values for 3 points");
  // Equal times are fine (two samples in one millisecond), as are the pressure's bounds themselves.
  EXPECT_TRUE(parseSketch(replaced("[0, 16, 33], \"pressure\": [0.5, 0.6, 1]", "[16, 16, 16], \"pressure\": [0, 0, 1]")));
}

TEST(SketchStrokes, RefusesTooMuchNamingTheLimit) {
  EXPECT_TRUE(parseSketch(documentOfPoints({maxSketchPoints - 1, 1})));
  expectRefused(documentOfPoints({maxSketchPoints - 1, 2}), "strokes[1].points: takes the sketch past its limit of 200000 points");
  expectRefused(documentOfPoints({maxSketchPoints + 1}), "strokes[0].points: takes the sketch past its limit of 200000 points");
  EXPECT_TRUE(parseSketch(documentOfPoints(std::vector<std::size_t>(maxSketchStrokes, 1))));
  expectRefused(documentOfPoints(std::vector<std::size_t>(maxSketchStrokes + 1, 1)), "strokes: 1001 strokes, more than the limit of 1000");
}

TEST(SketchStrokes, TheCallerNamesTheFile) {
  const auto sketch = parseSketch(replaced("[0.5, 0.6, 1]", "[0.5, 1.5, 1]"));
  ASSERT_FALSE(sketch);
  EXPECT_EQ(sketch.error().context("sketch.json").message, "sketch.json: strokes[0].pressure[1]: 1.5 is outside [0, 1]");
}

}  // namespace
}  // namespace scanstation::garment
