#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "scanstation/rig/camera_model.hpp"
#include "scanstation/rig/rig_toml.hpp"

namespace scanstation {
namespace {

// The camera and projector models of a shipped rig (every head of a shipped rig uses the same two).
std::vector<CameraModel> shippedModels(const std::string& file) {
  auto rig = loadRigToml(std::string(SCANSTATION_SOURCE_DIR) + "/config/rigs/" + file);
  EXPECT_TRUE(rig) << rig.error().message;
  if (!rig) return {};
  return {rig->heads.front().camera.model, rig->heads.front().projector.model};
}

// Pixel positions across the whole image: a grid with the image's outer edges (pixel centres
// at integers, so the image spans -0.5 .. width - 0.5) and its principal point.
std::vector<Eigen::Vector2d> pixelsAcross(const CameraModel& m) {
  std::vector<Eigen::Vector2d> pixels{{m.cx, m.cy}};
  const int steps = 16;
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; j <= steps; ++j) {
      pixels.emplace_back(-0.5 + m.width * double(i) / steps, -0.5 + m.height * double(j) / steps);
    }
  }
  return pixels;
}

void expectProperRotation(const Eigen::Matrix3d& r) {
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

void expectVectorNear(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tolerance) {
  EXPECT_LT((actual - expected).norm(), tolerance) << "actual " << actual.transpose() << ", expected "
                                                   << expected.transpose();
}

class ShippedModel : public testing::TestWithParam<std::string> {};

TEST_P(ShippedModel, ProjectingTheRayOfAPixelGivesThePixelBack) {
  for (const CameraModel& model : shippedModels(GetParam())) {
    for (const Eigen::Vector2d& pixel : pixelsAcross(model)) {
      const Eigen::Vector3d ray = model.rayDirection(pixel);
      EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
      EXPECT_GT(ray.z(), 0.0);
      // Any point along the ray, near or far, lands on the same pixel.
      for (double depth : {1.0, 1100.0}) {
        const auto back = model.project(depth * ray);
        ASSERT_TRUE(back.has_value());
        EXPECT_LT((*back - pixel).norm(), 1e-6) << model.width << "x" << model.height << " model, pixel "
                                                << pixel.transpose() << " came back as " << back->transpose();
      }
    }
  }
}

TEST_P(ShippedModel, DistortionMovesTheImageCornersButNotThePrincipalPoint) {
  for (const CameraModel& model : shippedModels(GetParam())) {
    const Eigen::Vector3d axisRay = model.rayDirection({model.cx, model.cy});
    expectVectorNear(axisRay, Eigen::Vector3d::UnitZ(), 1e-15);
    // A corner's ray differs from the undistorted pinhole ray: the test above would also pass
    // with the distortion ignored on both sides, this one would not.
    CameraModel pinhole = model;
    pinhole.distortion = {};
    const Eigen::Vector2d corner(-0.5, -0.5);
    EXPECT_GT((model.rayDirection(corner) - pinhole.rayDirection(corner)).norm(), 1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(Rigs, ShippedModel, testing::Values("tc2-12.toml", "tc2-12-test.toml"));

CameraModel headCamera() {
  CameraModel m;
  m.width = 1280;
  m.height = 1024;
  m.fx = m.fy = 1000;
  m.cx = 639.5;
  m.cy = 511.5;
  return m;
}

TEST(CameraModel, UndistortInvertsDistortWithTangentialTerms) {
  CameraModel m = headCamera();
  m.distortion = {-0.12, 0.05, 0.001, -0.002, 0.01};
  for (const Eigen::Vector2d& pixel : pixelsAcross(m)) {
    const Eigen::Vector2d distorted((pixel.x() - m.cx) / m.fx, (pixel.y() - m.cy) / m.fy);
    const Eigen::Vector2d undistorted = m.undistortNormalized(distorted);
    EXPECT_LT((m.distortNormalized(undistorted) - distorted).norm(), 1e-10) << "pixel " << pixel.transpose();
  }
}

TEST(CameraModel, ProjectsThroughThePinholeWithOpenCvAxes) {
  const CameraModel m = headCamera();
  const auto centre = m.project({0, 0, 1000});
  ASSERT_TRUE(centre.has_value());
  EXPECT_EQ(*centre, Eigen::Vector2d(m.cx, m.cy));
  // +x right and +y down in the image: 100 mm right and 50 mm down at 1 m is (100, 50) px at f = 1000.
  const auto offset = m.project({100, 50, 1000});
  ASSERT_TRUE(offset.has_value());
  EXPECT_NEAR(offset->x(), m.cx + 100, 1e-12);
  EXPECT_NEAR(offset->y(), m.cy + 50, 1e-12);
}

TEST(CameraModel, PointsAtOrBehindTheOpticalCentreDoNotProject) {
  const CameraModel m = headCamera();
  EXPECT_FALSE(m.project({0, 0, 0}).has_value());
  EXPECT_FALSE(m.project({10, 10, -100}).has_value());
}

TEST(CameraModel, ContainsSpansHalfAPixelBeyondTheOuterPixelCentres) {
  const CameraModel m = headCamera();
  EXPECT_TRUE(m.contains({-0.5, -0.5}));
  EXPECT_TRUE(m.contains({1279.49, 1023.49}));
  EXPECT_FALSE(m.contains({-0.51, 100}));
  EXPECT_FALSE(m.contains({100, -0.51}));
  EXPECT_FALSE(m.contains({1279.5, 100}));
  EXPECT_FALSE(m.contains({100, 1023.5}));
}

TEST(Pose, LookAtHorizontallyLooksAtTheTargetWithYDownAndNoRoll) {
  const Eigen::Vector3d target(0, 1000, 0);
  for (int degrees = 0; degrees < 360; degrees += 15) {
    const double a = degrees * std::numbers::pi / 180;
    const Eigen::Vector3d position = target + 1100 * Eigen::Vector3d(std::sin(a), 0, std::cos(a));
    const auto pose = Pose::lookAt(position, target, Eigen::Vector3d::UnitY());
    ASSERT_TRUE(pose.has_value()) << degrees << " degrees";
    expectProperRotation(pose->rotation);
    expectVectorNear(pose->translation, position, 1e-12);
    expectVectorNear(pose->rotation.col(2), (target - position).normalized(), 1e-12);
    expectVectorNear(pose->rotation.col(1), -Eigen::Vector3d::UnitY(), 1e-12);
    EXPECT_NEAR(pose->rotation.col(0).y(), 0.0, 1e-12);
    // The target lies on the local +z axis, 1100 mm ahead.
    expectVectorNear(pose->applyInverse(target), Eigen::Vector3d(0, 0, 1100), 1e-9);
  }
}

TEST(Pose, LookAtFromTheFrontPutsTheViewersRightOnImageRightAndUpOnImageTop) {
  // A camera in front of the subject (+Z) looking back at it: world +X (the subject's left, the
  // viewer's right) is image right, world +Y is image up (smaller pixel rows).
  const auto pose = Pose::lookAt({0, 1000, 1100}, {0, 1000, 0}, Eigen::Vector3d::UnitY());
  ASSERT_TRUE(pose.has_value());
  const CameraModel m = headCamera();
  const auto right = m.project(pose->applyInverse({100, 1000, 0}));
  const auto up = m.project(pose->applyInverse({0, 1100, 0}));
  ASSERT_TRUE(right.has_value());
  ASSERT_TRUE(up.has_value());
  EXPECT_GT(right->x(), m.cx + 1);
  EXPECT_NEAR(right->y(), m.cy, 1e-9);
  EXPECT_LT(up->y(), m.cy - 1);
  EXPECT_NEAR(up->x(), m.cx, 1e-9);
}

TEST(Pose, LookAtDownwardKeepsTheImageRowsLevel) {
  const Eigen::Vector3d position(1100, 1700, 0), target(0, 1550, 0);
  const auto pose = Pose::lookAt(position, target, Eigen::Vector3d::UnitY());
  ASSERT_TRUE(pose.has_value());
  expectProperRotation(pose->rotation);
  expectVectorNear(pose->rotation.col(2), (target - position).normalized(), 1e-12);
  EXPECT_NEAR(pose->rotation.col(0).y(), 0.0, 1e-12);  // no roll: the x axis stays horizontal
  EXPECT_LT(pose->rotation.col(1).y(), -0.9);          // y still points mostly down
}

TEST(Pose, LookAtRefusesATargetAtThePositionOrStraightAlongUp) {
  const Eigen::Vector3d p(0, 1000, 1100);
  EXPECT_FALSE(Pose::lookAt(p, p, Eigen::Vector3d::UnitY()).has_value());
  EXPECT_FALSE(Pose::lookAt(p, p + Eigen::Vector3d(0, 500, 0), Eigen::Vector3d::UnitY()).has_value());
  EXPECT_FALSE(Pose::lookAt(p, p - Eigen::Vector3d(0, 500, 0), Eigen::Vector3d::UnitY()).has_value());
}

TEST(Pose, ApplyInverseUndoesApplyAndProductsCompose) {
  const auto outer = Pose::lookAt({1100, 350, 0}, {0, 350, 0}, Eigen::Vector3d::UnitY());
  const auto inner = Pose::lookAt({250, 0, 0}, {0, 0, 1100}, -Eigen::Vector3d::UnitY());
  ASSERT_TRUE(outer && inner);
  const Eigen::Vector3d p(12.5, -40, 900);
  expectVectorNear(outer->applyInverse(outer->apply(p)), p, 1e-9);
  expectVectorNear((*outer * *inner).apply(p), outer->apply(inner->apply(p)), 1e-9);
  expectProperRotation((*outer * *inner).rotation);
}

}  // namespace
}  // namespace scanstation
