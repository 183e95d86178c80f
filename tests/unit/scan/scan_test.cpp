// Decoding and triangulation of one head, on frames and codes built analytically in the test:
// a known projector column per camera pixel is rendered through PatternSet::intensity (no
// synthesiser), and known surfaces give the exact column each pixel must triangulate from.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "scanstation/rig/rig_toml.hpp"
#include "scanstation/scan/decode.hpp"
#include "scanstation/scan/triangulate.hpp"

namespace scanstation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBlack = 10;   // the camera's level with the projector off
constexpr double kWhite = 200;  // and full on

// --- The shipped rigs -----------------------------------------------------------------------

const RigDefinition& shippedRig(const std::string& file) {
  static std::map<std::string, RigDefinition> loaded;
  auto at = loaded.find(file);
  if (at == loaded.end()) {
    auto rig = loadRigToml(std::string(SCANSTATION_SOURCE_DIR) + "/config/rigs/" + file);
    if (!rig) throw std::runtime_error(rig.error().message);
    at = loaded.emplace(file, std::move(*rig)).first;
  }
  return at->second;
}

const Head& shippedHead(const RigDefinition& rig, const std::string& id) {
  const Head* head = rig.findHead(id);
  if (head == nullptr) throw std::runtime_error("no head " + id + " in " + rig.name);
  return *head;
}

std::size_t pixelCount(const CameraModel& camera) { return std::size_t(camera.width) * std::size_t(camera.height); }

// --- Rendering frames -----------------------------------------------------------------------

// What one projector at projector column u (NaN: it does not reach the pixel) adds to the
// camera's black level in one frame, white - black at full on.
double litLevel(const PatternSet& patterns, const PatternFrame& frame, double u, int projectorWidth,
                double black = kBlack, double white = kWhite) {
  if (std::isnan(u)) return black;
  return black + (white - black) * patterns.intensity(frame, u, projectorWidth);
}

// The rig's frames as an 8-bit camera records them, where `level(frame, pixel)` is the light a
// pixel receives, with seeded Gaussian noise of `noiseSigma` levels.
template <typename Level>
std::vector<GrayImage> renderFrames(const PatternSet& patterns, const CameraModel& camera, Level level,
                                    double noiseSigma = 0, unsigned seed = 1) {
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0, noiseSigma > 0 ? noiseSigma : 1);
  std::vector<GrayImage> frames;
  for (const PatternFrame& frame : patterns.frames()) {
    GrayImage image(camera.width, camera.height);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
      const double value = level(frame, i) + (noiseSigma > 0 ? noise(random) : 0.0);
      image.pixels[i] = std::uint8_t(std::clamp(value, 0.0, 255.0) + 0.5);  // rounded: it is not negative
    }
    frames.push_back(std::move(image));
  }
  return frames;
}

// Frames of one head's projector lighting `columns` (one per camera pixel, NaN where unlit).
std::vector<GrayImage> renderColumns(const RigDefinition& rig, const Head& head, const std::vector<double>& columns,
                                     double noiseSigma = 0, double white = kWhite) {
  const int projectorWidth = head.projector.model.width;
  return renderFrames(
      rig.patterns, head.camera.model,
      [&](const PatternFrame& frame, std::size_t i) {
        return litLevel(rig.patterns, frame, columns[i], projectorWidth, kBlack, white);
      },
      noiseSigma);
}

// Swaps a Gray bit's frame and inverse at one pixel: the pixel reads that bit wrong.
void flipGrayBit(std::vector<GrayImage>& frames, int bit, std::size_t pixel) {
  std::swap(frames[std::size_t(2 + 2 * bit)].pixels[pixel], frames[std::size_t(3 + 2 * bit)].pixels[pixel]);
}

// --- Columns to decode ----------------------------------------------------------------------

// A ramp across the image over the whole projector, each row shifted by a fraction of a
// camera pixel so that every sub-pixel position of every stripe and period occurs.
std::vector<double> rampColumns(const CameraModel& camera, int projectorWidth) {
  std::vector<double> columns;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x)
      columns.push_back(-0.45 + (projectorWidth - 0.1) * (x + double(y) / camera.height) / camera.width);
  return columns;
}

// A sine over the image (not monotonic: the column runs both ways), also over the whole projector.
std::vector<double> sineColumns(const CameraModel& camera, int projectorWidth) {
  std::vector<double> columns;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x)
      columns.push_back((projectorWidth - 1) / 2.0 +
                        (projectorWidth / 2.0 - 0.05) *
                            std::sin(2 * std::numbers::pi * (1.5 * x / camera.width + 0.5 * y / camera.height)));
  return columns;
}

struct ColumnErrors {
  std::size_t compared = 0;  // pixels with a true column
  std::size_t invalid = 0;   // of those, decoded as invalid
  double rms = 0, max = 0;   // over the valid ones, projector pixels
};

ColumnErrors columnErrors(const ProjectorCodes& codes, const std::vector<double>& truth) {
  ColumnErrors errors;
  double sumSquares = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (std::isnan(truth[i])) continue;
    ++errors.compared;
    if (std::isnan(codes.column[i])) {
      ++errors.invalid;
      continue;
    }
    const double error = std::abs(double(codes.column[i]) - truth[i]);
    sumSquares += error * error;
    errors.max = std::max(errors.max, error);
  }
  const std::size_t valid = errors.compared - errors.invalid;
  if (valid > 0) errors.rms = std::sqrt(sumSquares / double(valid));
  return errors;
}

// Every pixel's code is consistent: NaN with confidence 0, or a column with confidence in
// (0, 1]; `valid` counts the latter.
void expectConsistent(const ProjectorCodes& codes) {
  std::size_t valid = 0;
  for (std::size_t i = 0; i < codes.column.size(); ++i) {
    if (std::isnan(codes.column[i])) {
      ASSERT_EQ(codes.confidence[i], 0.f) << "pixel " << i;
    } else {
      ASSERT_GT(codes.confidence[i], 0.f) << "pixel " << i;
      ASSERT_LE(codes.confidence[i], 1.f) << "pixel " << i;
      ++valid;
    }
  }
  EXPECT_EQ(codes.valid, valid);
}

// --- Decoding -------------------------------------------------------------------------------

class Decode : public testing::Test {
 protected:
  const RigDefinition& rig_ = shippedRig("tc2-12-test.toml");
  const Head& head_ = shippedHead(rig_, "front-mid");
  const CameraModel& camera_ = head_.camera.model;
  const int projectorWidth_ = head_.projector.model.width;
  const int bits_ = rig_.patterns.grayBits;
  const double stripeWidth_ = double(projectorWidth_) / double(1 << bits_);

  ProjectorCodes decode(const std::vector<GrayImage>& frames, const DecodeOptions& options = {}) const {
    auto codes = decodeHead(rig_, head_, frames, options);
    EXPECT_TRUE(codes) << codes.error().message;
    if (!codes) return {};
    EXPECT_EQ(codes->width, camera_.width);
    EXPECT_EQ(codes->height, camera_.height);
    expectConsistent(*codes);
    return std::move(*codes);
  }
};

TEST_F(Decode, NoiseFreeRecoversEveryColumn) {
  for (const auto& [name, columns] : {std::pair{"ramp", rampColumns(camera_, projectorWidth_)},
                                      std::pair{"sine", sineColumns(camera_, projectorWidth_)}}) {
    SCOPED_TRACE(name);
    const ProjectorCodes codes = decode(renderColumns(rig_, head_, columns));
    const ColumnErrors errors = columnErrors(codes, columns);
    EXPECT_EQ(errors.invalid, 0u);
    EXPECT_EQ(codes.valid, pixelCount(camera_));
    RecordProperty(std::string(name) + "_max_px", std::to_string(errors.max));
    EXPECT_LT(errors.max, 0.05) << "rms " << errors.rms;
    for (float confidence : codes.confidence) ASSERT_EQ(confidence, 1.f);  // B = 95 > referenceModulation
  }
}

TEST_F(Decode, NoisyFramesGiveSmallErrorsAndNoSpikes) {
  const std::vector<double> columns = rampColumns(camera_, projectorWidth_);
  const ProjectorCodes codes = decode(renderColumns(rig_, head_, columns, /*noiseSigma=*/2));
  const ColumnErrors errors = columnErrors(codes, columns);
  RecordProperty("rms_px", std::to_string(errors.rms));
  RecordProperty("max_px", std::to_string(errors.max));
  RecordProperty("invalid", std::to_string(errors.invalid));
  // Noise of 2 levels on a sinusoid of amplitude 95: about 0.04 px RMS expected.
  EXPECT_LT(errors.rms, 0.06);
  EXPECT_LT(errors.max, 1.0);  // no pixel unwrapped into the wrong period
  // Only the columns within noise of the projector's outer edges may fall outside it.
  EXPECT_LT(errors.invalid, errors.compared / 1000);
}

// The Gray bit that changes at the stripe boundary nearest to column u, and how far (in
// projector pixels) u is from it; nullopt next to the projector's outer edges.
struct Boundary {
  int bit;
  double distance;
};

std::optional<Boundary> nearestBoundary(double u, int projectorWidth, int bits) {
  const double stripeWidth = double(projectorWidth) / double(1 << bits);
  const double position = (u + 0.5) / stripeWidth;
  const int stripe = int(std::floor(position));
  const int neighbour = position - stripe < 0.5 ? stripe - 1 : stripe + 1;
  if (neighbour < 0 || neighbour >= (1 << bits)) return std::nullopt;
  const unsigned changed = unsigned(grayCode(stripe) ^ grayCode(neighbour));  // Gray: one bit
  return Boundary{bits - 1 - std::countr_zero(changed), std::abs(std::round(position) - position) * stripeWidth};
}

// The classic error: a pixel right at a stripe boundary reads the bit that changes there as
// its neighbour's. The phase must put it back, not leave a spike of a stripe.
TEST_F(Decode, GrayBitMisreadAtItsStripeBoundaryIsCorrected) {
  const std::vector<double> columns = rampColumns(camera_, projectorWidth_);
  for (const bool finestOnly : {true, false}) {
    SCOPED_TRACE(finestOnly ? "the finest bit at its edges" : "every bit at its edges");
    std::vector<GrayImage> frames = renderColumns(rig_, head_, columns);
    std::vector<std::size_t> flipped;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const auto boundary = nearestBoundary(columns[i], projectorWidth_, bits_);
      if (!boundary || boundary->distance > 0.5 || (finestOnly && boundary->bit != bits_ - 1)) continue;
      flipGrayBit(frames, boundary->bit, i);
      flipped.push_back(i);
    }
    ASSERT_GT(flipped.size(), columns.size() / 20);
    const ProjectorCodes codes = decode(frames);
    const ColumnErrors errors = columnErrors(codes, columns);
    EXPECT_EQ(errors.invalid, 0u);
    EXPECT_LT(errors.max, 0.05);
  }
}

int grayToBinary(int gray) {
  int binary = 0;
  for (; gray != 0; gray >>= 1) binary ^= gray;
  return binary;
}

// A flipped most significant bit puts the Gray word half the projector away. Where the phase
// disagrees with that stripe the pixel must be rejected. Where the phase happens to agree with
// it (to within the one stripe allowed for boundary errors) the frames are those of a column
// in that stripe, which no decoder can tell apart: then the decoded column must be that one,
// never a third.
TEST_F(Decode, FlippedMostSignificantBitIsRejectedWhereThePhaseDisagrees) {
  const std::vector<double> columns = rampColumns(camera_, projectorWidth_);
  std::vector<GrayImage> frames = renderColumns(rig_, head_, columns);
  for (std::size_t i = 0; i < columns.size(); ++i) flipGrayBit(frames, 0, i);
  const ProjectorCodes codes = decode(frames);

  const DecodeOptions options;
  const double tolerance = options.maxCodeDisagreement * stripeWidth_;
  const double period = rig_.patterns.phasePeriodPx;
  std::size_t rejected = 0, mustReject = 0, far = 0;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const double u = columns[i];
    const int stripe = int(std::floor((u + 0.5) / stripeWidth_));
    const int wrongStripe = grayToBinary(grayCode(stripe) ^ (1 << (bits_ - 1)));
    const double wrongCentre = (wrongStripe + 0.5) * stripeWidth_ - 0.5;
    // The column with u's phase nearest the wrong stripe: the only one the frames could mean.
    const double alias = u + period * std::round((wrongCentre - u) / period);
    const double disagreement = std::abs(alias - wrongCentre);
    const bool decoded = !std::isnan(codes.column[i]);
    rejected += decoded ? 0 : 1;
    if (disagreement > tolerance + 0.1) {
      ++mustReject;
      EXPECT_FALSE(decoded) << "pixel " << i << " (column " << u << ") decoded to " << codes.column[i];
    } else if (decoded) {
      EXPECT_NEAR(codes.column[i], alias, 0.05) << "pixel " << i << " (column " << u << ")";
      far += std::abs(alias - u) > stripeWidth_ ? 1 : 0;
    }
  }
  RecordProperty("rejected", std::to_string(rejected));
  RecordProperty("decoded_far", std::to_string(far));
  RecordProperty("pixels", std::to_string(columns.size()));
  EXPECT_GT(mustReject, columns.size() / 3);
  EXPECT_GE(rejected, mustReject);
}

// The level of a pixel whose true projector column is u, in one frame.
using Level = std::function<double(const PatternSet&, const PatternFrame&, double u, int projectorWidth)>;

Level oneProjector(double black, double white) {
  return [=](const PatternSet& patterns, const PatternFrame& frame, double u, int projectorWidth) {
    return litLevel(patterns, frame, u, projectorWidth, black, white);
  };
}

// Interference: two projectors of half the contrast each, the second lighting the column
// `offset` pixels further on (wrapping round the projector).
Level twoProjectors(double offset) {
  return [=](const PatternSet& patterns, const PatternFrame& frame, double u, int projectorWidth) {
    const double half = (kWhite - kBlack) / 2;
    const double v = std::fmod(u + offset + 0.5, double(projectorWidth)) - 0.5;
    return kBlack +
           half * (patterns.intensity(frame, u, projectorWidth) + patterns.intensity(frame, v, projectorWidth));
  };
}

// Bands of rows, each lit one way, in one image: each pixel is judged on its own.
TEST_F(Decode, RejectsLowContrastSaturationAndInterference) {
  struct Band {
    const char* name;
    Level level;
    float confidence;  // expected; 0: invalid
  };
  const double period = rig_.patterns.phasePeriodPx;
  const std::vector<Band> bands = {
      {"full contrast", oneProjector(kBlack, kWhite), 1.f},
      {"dim: white - black = 60, B = 30", oneProjector(kBlack, kBlack + 60), 0.5f},
      {"too little contrast", oneProjector(100, 110), 0.f},
      {"saturated white", oneProjector(kBlack, 252), 0.f},
      {"two projectors half the projector apart", twoProjectors(projectorWidth_ / 2.0), 0.f},
      {"two projectors half a period apart", twoProjectors(period / 2), 0.f},
      {"two projectors a quarter period apart", twoProjectors(period / 4), 0.f},
  };
  const std::vector<double> columns = rampColumns(camera_, projectorWidth_);
  const auto bandOf = [&](std::size_t i) {
    return (i / std::size_t(camera_.width)) * bands.size() / pixelCount(camera_);
  };
  const ProjectorCodes codes =
      decode(renderFrames(rig_.patterns, camera_, [&](const PatternFrame& frame, std::size_t i) {
        return bands[bandOf(i)].level(rig_.patterns, frame, columns[i], projectorWidth_);
      }));

  std::vector<std::size_t> failures(bands.size(), 0);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const Band& band = bands[bandOf(i)];
    const bool ok = band.confidence > 0 ? std::abs(codes.confidence[i] - band.confidence) < 0.03f &&
                                              std::abs(codes.column[i] - columns[i]) < 0.1
                                        : std::isnan(codes.column[i]) && codes.confidence[i] == 0.f;
    failures[bandOf(i)] += ok ? 0 : 1;
  }
  for (std::size_t b = 0; b < bands.size(); ++b) EXPECT_EQ(failures[b], 0u) << bands[b].name;
}

TEST_F(Decode, RejectsAWrongFrameCount) {
  std::vector<GrayImage> frames = renderColumns(rig_, head_, rampColumns(camera_, projectorWidth_));
  for (const int change : {-1, +1}) {
    std::vector<GrayImage> wrong = frames;
    if (change < 0) {
      wrong.pop_back();
    } else {
      wrong.push_back(frames.back());
    }
    const auto codes = decodeHead(rig_, head_, wrong);
    ASSERT_FALSE(codes);
    EXPECT_EQ(codes.error().code, ErrorCode::InvalidInput);
    EXPECT_NE(codes.error().message.find("head front-mid"), std::string::npos) << codes.error().message;
    EXPECT_NE(codes.error().message.find(std::to_string(wrong.size()) + " frames"), std::string::npos)
        << codes.error().message;
  }
}

TEST_F(Decode, RejectsAWrongFrameSize) {
  const std::vector<GrayImage> frames = renderColumns(rig_, head_, rampColumns(camera_, projectorWidth_));
  for (const auto& [width, height] :
       {std::pair{camera_.width - 1, camera_.height}, std::pair{camera_.width, camera_.height + 1},
        std::pair{camera_.width * 2, camera_.height / 2}}) {
    std::vector<GrayImage> wrong = frames;
    wrong[5] = GrayImage(width, height, 100);
    const auto codes = decodeHead(rig_, head_, wrong);
    ASSERT_FALSE(codes);
    EXPECT_EQ(codes.error().code, ErrorCode::InvalidInput);
    const std::string& message = codes.error().message;
    EXPECT_NE(message.find("head front-mid"), std::string::npos) << message;
    EXPECT_NE(message.find("frame 5"), std::string::npos) << message;
    EXPECT_NE(message.find(std::to_string(width) + "x" + std::to_string(height)), std::string::npos) << message;
  }
}

// --- Analytic surfaces ----------------------------------------------------------------------

struct Plane {
  Eigen::Vector3d normal;  // unit
  double offset;           // the points p with normal . p = offset
};

struct Sphere {
  Eigen::Vector3d centre;
  double radius;
};

using Surface = std::variant<Plane, Sphere>;

// The nearest hit in front of `origin` along the unit `direction`, as the distance.
std::optional<double> rayHit(const Plane& plane, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  const double along = plane.normal.dot(direction);
  if (std::abs(along) < 1e-12) return std::nullopt;
  const double t = (plane.offset - plane.normal.dot(origin)) / along;
  return t > 0 ? std::optional(t) : std::nullopt;
}

std::optional<double> rayHit(const Sphere& sphere, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  const Eigen::Vector3d fromCentre = origin - sphere.centre;
  const double b = fromCentre.dot(direction);
  const double discriminant = b * b - (fromCentre.squaredNorm() - sphere.radius * sphere.radius);
  if (discriminant < 0) return std::nullopt;
  const double t = -b - std::sqrt(discriminant);
  return t > 0 ? std::optional(t) : std::nullopt;
}

double distanceTo(const Plane& plane, const Eigen::Vector3d& p) { return std::abs(plane.normal.dot(p) - plane.offset); }
double distanceTo(const Sphere& sphere, const Eigen::Vector3d& p) {
  return std::abs((p - sphere.centre).norm() - sphere.radius);
}

// The exact projector column that lights what each camera pixel sees of `surface` (NaN where
// the pixel's ray misses it or the point is outside the projector's image; the projector's
// own view is not checked for occlusion, which the geometry of the column does not need).
// Only every `rowStep`-th row is computed, the others are left unlit.
std::vector<double> trueColumns(const Head& head, const Surface& surface, int rowStep = 1) {
  const CameraModel& camera = head.camera.model;
  const CameraModel& projector = head.projector.model;
  const Pose worldFromProjector = head.worldFromProjector();
  std::vector<double> columns(pixelCount(camera), kNaN);
  for (int y = 0; y < camera.height; y += rowStep)
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d origin = head.worldFromCamera.translation;
      const Eigen::Vector3d direction = head.worldFromCamera.rotation * camera.rayDirection({double(x), double(y)});
      const auto t = std::visit([&](const auto& s) { return rayHit(s, origin, direction); }, surface);
      if (!t) continue;
      const auto lit = projector.project(worldFromProjector.applyInverse(origin + *t * direction));
      if (lit && projector.contains(*lit))
        columns[std::size_t(y) * std::size_t(camera.width) + std::size_t(x)] = lit->x();
    }
  return columns;
}

ProjectorCodes codesOf(const CameraModel& camera, const std::vector<double>& columns) {
  ProjectorCodes codes;
  codes.width = camera.width;
  codes.height = camera.height;
  for (const double u : columns) {
    codes.column.push_back(float(u));
    codes.confidence.push_back(std::isnan(u) ? 0.f : 1.f);
    codes.valid += std::isnan(u) ? 0 : 1;
  }
  return codes;
}

struct SurfaceErrors {
  std::size_t valid = 0;
  double rms = 0, max = 0;  // mm
};

// Checks that the cloud is organised like the codes, that invalid codes gave invalid points
// and valid ones points with their confidence, and measures the distance of those to `surface`.
SurfaceErrors surfaceErrors(const OrganisedCloud& cloud, const ProjectorCodes& codes, const Surface& surface) {
  SurfaceErrors errors;
  EXPECT_EQ(cloud.width, codes.width);
  EXPECT_EQ(cloud.height, codes.height);
  EXPECT_EQ(cloud.points.size(), codes.column.size());
  EXPECT_EQ(cloud.confidence.size(), codes.column.size());
  double sumSquares = 0;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    if (!cloud.isValid(i)) {
      EXPECT_EQ(cloud.confidence[i], 0.f) << "pixel " << i;
      EXPECT_TRUE(p.array().isNaN().all()) << "pixel " << i;
      continue;
    }
    EXPECT_EQ(cloud.confidence[i], codes.confidence[i]) << "pixel " << i << ": from an invalid code";
    EXPECT_TRUE(p.allFinite()) << "pixel " << i;
    ++errors.valid;
    const double d = std::visit([&](const auto& s) { return distanceTo(s, p); }, surface);
    sumSquares += d * d;
    errors.max = std::max(errors.max, d);
  }
  EXPECT_EQ(cloud.valid, errors.valid);
  if (errors.valid > 0) errors.rms = std::sqrt(sumSquares / double(errors.valid));
  return errors;
}

// --- Triangulation --------------------------------------------------------------------------

// A plane through `point`, facing along `normal` (of any length).
Plane planeThrough(const Eigen::Vector3d& normal, const Eigen::Vector3d& point) {
  const Eigen::Vector3d n = normal.normalized();
  return Plane{n, n.dot(point)};
}

// A surface given in a local frame, in its parent's.
Surface placed(const Plane& plane, const Pose& parentFromLocal) {
  const Eigen::Vector3d n = parentFromLocal.rotation * plane.normal;
  return Plane{n, plane.offset + n.dot(parentFromLocal.translation)};
}
Surface placed(const Sphere& sphere, const Pose& parentFromLocal) {
  return Sphere{parentFromLocal.apply(sphere.centre), sphere.radius};
}
Surface placed(const Surface& surface, const Pose& parentFromLocal) {
  return std::visit([&](const auto& s) { return placed(s, parentFromLocal); }, surface);
}

// A surface in a head's camera frame: x right, y down, z along the optical axis (mm).
struct SurfaceCase {
  const char* name;
  Surface inCamera;
};

void PrintTo(const SurfaceCase& surface, std::ostream* os) { *os << surface.name; }

const SurfaceCase kSurfaces[] = {
    {"facing_plane_at_800", planeThrough({0, 0, 1}, {0, 0, 800})},
    {"facing_plane_at_1400", planeThrough({0, 0, 1}, {0, 0, 1400})},
    {"tilted_plane", planeThrough({0.5, -0.3, 1}, {0, 0, 1000})},
    {"sphere", Sphere{{30, -20, 1150}, 400}},
};

class Triangulate : public testing::TestWithParam<std::tuple<const char*, SurfaceCase>> {
 protected:
  const RigDefinition& rig_ = shippedRig("tc2-12-test.toml");
  const Head& head_ = shippedHead(rig_, std::get<0>(GetParam()));
  const Surface surface_ = placed(std::get<1>(GetParam()).inCamera, head_.worldFromCamera);
};

// Exact columns must triangulate onto the surface, up to what the triangulator's shortcuts
// cost. Measured, the worst is 0.0105 mm, in a corner of the plane at 1400 mm (1700 mm along the
// ray, where a thousandth of a projector pixel is 0.04 mm): 0.0056 mm of it from the table of the
// projector's distortion over 4-row steps, 0.007 mm from finding the projector row in one pass
// (0.03 rows off there), 0.0002 mm from single precision.
constexpr double kTriangulationBoundMm = 0.012;

TEST_P(Triangulate, ExactColumnsLandOnTheSurface) {
  const std::vector<double> columns = trueColumns(head_, surface_);
  const ProjectorCodes codes = codesOf(head_.camera.model, columns);
  ASSERT_GT(codes.valid, pixelCount(head_.camera.model) / 4);
  const OrganisedCloud cloud = HeadTriangulator(head_).triangulate(codes);
  EXPECT_EQ(cloud.headId, head_.id);
  EXPECT_TRUE(cloud.viewpoint.isApprox(head_.worldFromCamera.translation.cast<float>()));
  const SurfaceErrors errors = surfaceErrors(cloud, codes, surface_);
  EXPECT_EQ(errors.valid, codes.valid);  // every code at a sane distance and angle gives a point
  RecordProperty("max_mm", std::to_string(errors.max));
  RecordProperty("rms_mm", std::to_string(errors.rms));
  EXPECT_LT(errors.max, kTriangulationBoundMm) << "rms " << errors.rms;
}

TEST_P(Triangulate, InvalidCodesStayInvalidAndConfidenceCarriesOver) {
  ProjectorCodes codes = codesOf(head_.camera.model, trueColumns(head_, surface_));
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < codes.column.size(); ++i) {
    if (std::isnan(codes.column[i])) continue;
    if (i % 7 == 0) {  // a decoder's invalid pixel: NaN, confidence 0
      codes.column[i] = std::numeric_limits<float>::quiet_NaN();
      codes.confidence[i] = 0;
      ++dropped;
    } else if (i % 7 == 3) {  // confidence 0 alone marks a pixel invalid, whatever its column
      codes.confidence[i] = 0;
      ++dropped;
    } else {
      codes.confidence[i] = 0.1f + 0.1f * float(i % 10);
    }
  }
  codes.valid -= dropped;
  const OrganisedCloud cloud = HeadTriangulator(head_).triangulate(codes);
  const SurfaceErrors errors = surfaceErrors(cloud, codes, surface_);
  EXPECT_EQ(errors.valid, codes.valid);
  EXPECT_LT(errors.max, kTriangulationBoundMm);
}

INSTANTIATE_TEST_SUITE_P(TestRig, Triangulate,
                         testing::Combine(testing::Values("front-mid", "left-high"), testing::ValuesIn(kSurfaces)),
                         [](const auto& test) {  // not `info`: the macro's own parameter
                           std::string name = std::string(std::get<0>(test.param)) + "_" + std::get<1>(test.param).name;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(TriangulateCodes, OfAnotherSizeGiveNoPoints) {
  const Head& head = shippedHead(shippedRig("tc2-12-test.toml"), "front-mid");
  CameraModel smaller = head.camera.model;
  smaller.width /= 2;
  const ProjectorCodes codes = codesOf(smaller, std::vector<double>(pixelCount(smaller), 100.0));
  const OrganisedCloud cloud = HeadTriangulator(head).triangulate(codes);
  EXPECT_EQ(cloud.valid, 0u);
  EXPECT_EQ(cloud.points.size(), codes.column.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) ASSERT_FALSE(cloud.isValid(i));
}

// --- Decode, then triangulate ---------------------------------------------------------------

// The full-resolution station head on a wall through the platform's centre, 1100 mm in front
// of the camera, every 4th row lit (the rest dark, which must not decode): only the frames'
// 8-bit rounding stands between the cloud and the plane. That floor depends on the exposure:
// complementary phase frames (k and k + N/2) round with opposite errors, which leaves 0.0078
// projector px RMS at 190 levels of white - black (0.053 mm here) and 0.0066 px at 220 levels,
// so the white frame is exposed to 230, just under the decoder's saturation level of 250.
TEST(DecodeTriangulate, FullResolutionHeadOnAPlane) {
  const RigDefinition& rig = shippedRig("tc2-12.toml");
  const Head& head = shippedHead(rig, "front-mid");
  const Surface wall = placed(planeThrough({0, 0, 1}, {0, 0, 1100}), head.worldFromCamera);
  const std::vector<double> columns = trueColumns(head, wall, /*rowStep=*/4);
  auto codes = decodeHead(rig, head, renderColumns(rig, head, columns, /*noiseSigma=*/0, /*white=*/230));
  ASSERT_TRUE(codes) << codes.error().message;
  const ColumnErrors columnError = columnErrors(*codes, columns);
  const SurfaceErrors errors = surfaceErrors(HeadTriangulator(head).triangulate(*codes), *codes, wall);
  RecordProperty("column_rms_px", std::to_string(columnError.rms));
  RecordProperty("rms_mm", std::to_string(errors.rms));
  RecordProperty("max_mm", std::to_string(errors.max));
  EXPECT_GT(columnError.compared, pixelCount(head.camera.model) / 5);
  EXPECT_LT(columnError.invalid, columnError.compared / 1000);
  EXPECT_EQ(codes->valid, columnError.compared - columnError.invalid);  // no dark pixel decoded
  EXPECT_EQ(errors.valid, codes->valid);
  EXPECT_LT(errors.rms, 0.05);
}

}  // namespace
}  // namespace scanstation
