// The scene glb as `dress` and the daemon write it (a semantic body of tests/data, tight
// trousers and a T-shirt fitted over them), checked by the Khronos glTF validator
// (tools/gltf-validator, installed by `npm ci` there, as scripts/test.sh does): no errors and no
// warnings. Without node or the validator the test fails and says what to install: the glb's
// conformance is a requirement, not an extra.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "scanstation/body/semantic_body.hpp"
#include "scanstation/common/files.hpp"
#include "scanstation/garment/fit.hpp"
#include "scanstation/io/mesh_obj.hpp"
#include "scanstation/server/body_glb.hpp"
#include "test_recording.hpp"

namespace scanstation {
namespace {

namespace fs = std::filesystem;
const fs::path kValidator = fs::path(SCANSTATION_SOURCE_DIR) / "tools" / "gltf-validator";

// What a command printed on stdout, and how it exited.
struct CommandOutput {
  std::string out;
  int status = -1;
};

CommandOutput runCommand(const std::string& command) {
  CommandOutput result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) result.out.append(buffer, n);
  result.status = ::pclose(pipe);
  return result;
}

std::string shellQuoted(const fs::path& path) { return "'" + path.string() + "'"; }

// A body with trousers and a T-shirt over them: the three meshes of a dressed scene.
struct DressedBody {
  body::SemanticBody body;
  garment::Garment trousers, shirt;
};

DressedBody dressedBody() {
  DressedBody d;
  const TriangleMesh mesh = readObj(fs::path(SCANSTATION_SOURCE_DIR) / "tests/data/bodies/mh_female_average/body.obj").value();
  d.body = body::buildSemanticBody(*body::meshSections(mesh).value(), {}).value();
  const auto levels = garment::bodyLevels(body::keyLevelsOf(d.body.segmentation), d.body.measurements).value();
  const auto form = garment::DressForm::create(d.body.surface, levels).value();
  const auto fit = [&](const char* name, const garment::Garment* under) {
    const garment::GarmentSpec& spec = *garment::findGarment(name).value();
    return garment::fitGarment(form, spec, garment::resolveParameters(spec, levels, {}).value(), under).value().garment;
  };
  d.trousers = fit("tight_trousers", nullptr);
  d.shirt = fit("t_shirt", &d.trousers);
  return d;
}

TEST(SceneValidator, TheDressedSceneGlbHasNoErrorsAndNoWarnings) {
  const CommandOutput node = runCommand("node --version 2>/dev/null");
  ASSERT_EQ(node.status, 0) << "node is not installed: the glTF validator needs it (scripts/setup.sh installs nodejs and npm)";
  ASSERT_TRUE(fs::exists(kValidator / "node_modules" / "gltf-validator"))
      << "the glTF validator is not installed: run `npm ci` in " << kValidator << " (scripts/test.sh does)";

  const DressedBody dressed = dressedBody();
  const Scene scene{{server::bodySceneMesh(dressed.body.surface), server::garmentSceneMesh(dressed.trousers),
                     server::garmentSceneMesh(dressed.shirt)}};
  const test::TempFolder dir;
  const fs::path glb = dir.path() / "scene.glb";
  ASSERT_TRUE(writeFileAtomically(glb, sceneToGlb(scene).value()));

  const CommandOutput run = runCommand("node " + shellQuoted(kValidator / "validate.mjs") + " " + shellQuoted(glb));
  ASSERT_EQ(run.status, 0) << "the validator did not run: " << run.out;
  const nlohmann::json report = nlohmann::json::parse(run.out, nullptr, false);
  ASSERT_TRUE(report.is_object()) << "the validator's report is not JSON: " << run.out;
  const nlohmann::json& issues = report.at("issues");
  EXPECT_EQ(issues.at("numErrors"), 0) << issues.at("messages").dump(2);
  EXPECT_EQ(issues.at("numWarnings"), 0) << issues.at("messages").dump(2);
  // The validator read what was written: a material and a draw call per body part and per garment.
  EXPECT_EQ(report.at("info").at("materialCount"), body::bodyPartCount + 2);
  EXPECT_EQ(report.at("info").at("drawCallCount"), body::bodyPartCount + 2);
  std::printf("glTF validator: %d errors, %d warnings, %d infos, %d hints\n", issues.at("numErrors").get<int>(),
              issues.at("numWarnings").get<int>(), issues.at("numInfos").get<int>(), issues.at("numHints").get<int>());
}

}  // namespace
}  // namespace scanstation
