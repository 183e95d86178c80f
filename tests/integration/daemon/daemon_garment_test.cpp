// Pattern garments over HTTP, as the kiosk makes them: the library, a garment on a ready scan's
// body and another worn over it, a drag (PATCH) that refits both, each garment's glb, the scene
// as glb and obj + mtl, deletion; the requests it refuses; and a SIGKILL while garments are
// being written, after which nothing half-written is left or served. Sketched garments: a skirt
// drawn round the scan's body, a control point of its outline moved, before and after a restart;
// the sketches and changes it refuses.

#include <tiny_gltf.h>

#include <algorithm>
#include <thread>

#include "daemon_fixture.hpp"
#include "drawn_sketches.hpp"
#include "scanstation/body/body_files.hpp"

namespace scanstation::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

tinygltf::Model readGlb(const std::string& bytes) {
  tinygltf::TinyGLTF reader;
  tinygltf::Model model;
  std::string error, warning;
  EXPECT_TRUE(reader.LoadBinaryFromMemory(&model, &error, &warning,
                                          reinterpret_cast<const unsigned char*>(bytes.data()), unsigned(bytes.size())))
      << error;
  return model;
}

// A daemon with one ready customer scan, and its garments.
class DaemonGarments : public DaemonWithAScan {
 protected:
  std::string garments() const { return "/api/v1/scans/" + scan_.id + "/garments"; }
  // POST of a garment; checks the answer against the API document.
  httplib::Result post(const std::string& body) const {
    auto r = daemon_->client().Post(garments(), customer(), body, "application/json");
    EXPECT_TRUE(r && conformsToApi("POST", "/api/v1/scans/{id}/garments", r->status, r->body))
        << (r ? r->body : "no response");
    return r;
  }
};

TEST_F(DaemonGarments, PatternGarmentsFromTheLibraryToTheSceneAndAway) {
  httplib::Client client = daemon_->client();
  auto generic = client.Get("/api/v1/garments");
  ASSERT_TRUE(generic);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/garments", generic->status, generic->body));
  EXPECT_EQ(parse(generic)["body"], "generic");
  auto onBody = client.Get("/api/v1/garments?scan=" + scan_.id, customer());
  ASSERT_TRUE(onBody);
  ASSERT_EQ(onBody->status, 200) << onBody->body;
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/garments", 200, onBody->body));
  std::vector<std::string> names;
  const json library = parse(onBody);
  for (const json& g : library["garments"]) names.push_back(g["name"]);
  EXPECT_EQ(names,
            (std::vector<std::string>{"t_shirt", "long_sleeved_top", "tight_trousers", "loose_trousers", "shorts"}));

  auto trousers = post(R"({"pattern": "tight_trousers", "params": {"ease": 10}})");
  ASSERT_TRUE(trousers);
  ASSERT_EQ(trousers->status, 201) << trousers->body;
  const std::string trousersId = parse(trousers)["id"];
  EXPECT_EQ(trousers->get_header_value("Location"), garments() + "/" + trousersId);
  EXPECT_DOUBLE_EQ(parse(trousers)["params"]["ease"].get<double>(), 10.0);
  EXPECT_TRUE(parse(trousers)["params"].contains("waist")) << "every parameter's value, defaults too";
  auto shirt =
      post(R"({"pattern": "t_shirt", "strokes": {"hem": [[-150, 1000], [150, 1002]]}, "over": ")" + trousersId + "\"}");
  ASSERT_TRUE(shirt);
  ASSERT_EQ(shirt->status, 201) << shirt->body;
  const std::string shirtId = parse(shirt)["id"];
  EXPECT_NEAR(parse(shirt)["params"]["hem"].get<double>(), 1001.0, 0.01) << "the stroke's height";
  EXPECT_EQ(parse(shirt)["over"], trousersId);
  EXPECT_TRUE(events_->waitFor([&](const ReceivedEvent& e) {
    return e.type == "garment" && e.data["id"] == shirtId && e.data["change"] == "created";
  }));

  auto one = client.Get(garments() + "/" + shirtId, customer());
  ASSERT_TRUE(one);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}/garments/{gid}", one->status, one->body));
  EXPECT_EQ(parse(one)["pattern"], "t_shirt");
  auto list = client.Get(garments(), customer());
  ASSERT_TRUE(list);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}/garments", list->status, list->body));
  ASSERT_EQ(parse(list)["garments"].size(), 2u);
  EXPECT_EQ(parse(list)["garments"][0]["id"], trousersId);

  auto glb = client.Get(garments() + "/" + shirtId + ".glb", customer());
  ASSERT_TRUE(glb);
  ASSERT_EQ(glb->status, 200);
  EXPECT_EQ(glb->get_header_value("Content-Type"), "model/gltf-binary");
  EXPECT_EQ(readGlb(glb->body).nodes.at(0).name, "t_shirt");

  // A drag on the trousers: they are fitted again, and the shirt over them too.
  auto patched =
      client.Patch(garments() + "/" + trousersId, customer(), R"({"params": {"ease": 14}})", "application/json");
  ASSERT_TRUE(patched);
  ASSERT_EQ(patched->status, 200) << patched->body;
  EXPECT_TRUE(conformsToApi("PATCH", "/api/v1/scans/{id}/garments/{gid}", 200, patched->body));
  EXPECT_EQ(parse(patched)["garment"]["revision"], 2);
  EXPECT_DOUBLE_EQ(parse(patched)["garment"]["params"]["ease"].get<double>(), 14.0);
  EXPECT_EQ(parse(patched)["refitted"], json::array({shirtId}));
  EXPECT_EQ(parse(client.Get(garments() + "/" + shirtId, customer()))["revision"], 2);

  // A colour of the customer's own: a new revision in it, nothing refitted, and the scene in it.
  EXPECT_EQ(parse(patched)["garment"]["colour"], nullptr) << "the pattern's own";
  const std::string trousersGlb = client.Get(garments() + "/" + trousersId + ".glb", customer())->body;
  auto red = client.Patch(garments() + "/" + trousersId, customer(), R"({"colour": "#cc2200"})", "application/json");
  ASSERT_TRUE(red);
  ASSERT_EQ(red->status, 200) << red->body;
  EXPECT_TRUE(conformsToApi("PATCH", "/api/v1/scans/{id}/garments/{gid}", 200, red->body));
  EXPECT_EQ(parse(red)["garment"]["colour"], "#cc2200");
  EXPECT_EQ(parse(red)["garment"]["revision"], 3);
  EXPECT_EQ(parse(red)["refitted"], json::array());
  EXPECT_DOUBLE_EQ(parse(red)["garment"]["params"]["ease"].get<double>(), 14.0) << "the fit as it was";
  EXPECT_EQ(parse(client.Get(garments() + "/" + shirtId, customer()))["revision"], 2);
  EXPECT_TRUE(readGlb(client.Get(garments() + "/" + trousersId + ".glb", customer())->body).buffers.at(0).data ==
              readGlb(trousersGlb).buffers.at(0).data)
      << "the mesh is the one fitted before, vertex for vertex";

  auto scene = client.Get("/api/v1/scans/" + scan_.id + "/scene.glb", customer());
  ASSERT_TRUE(scene);
  ASSERT_EQ(scene->status, 200);
  const tinygltf::Model model = readGlb(scene->body);
  std::vector<std::string> nodes;
  for (const auto& node : model.nodes) nodes.push_back(node.name);
  EXPECT_EQ(nodes, (std::vector<std::string>{"body", "tight_trousers", "t_shirt"}));
  // #cc2200 in sRGB is (0.604, 0.016, 0) linear, as glTF keeps base colours.
  const auto trousersMaterial =
      std::ranges::find_if(model.materials, [](const tinygltf::Material& m) { return m.name == "tight_trousers"; });
  ASSERT_NE(trousersMaterial, model.materials.end());
  const std::vector<double>& colour = trousersMaterial->pbrMetallicRoughness.baseColorFactor;
  EXPECT_NEAR(colour[0], 0.604, 0.002);
  EXPECT_NEAR(colour[1], 0.016, 0.002);
  EXPECT_NEAR(colour[2], 0.0, 0.002);
  auto obj = client.Get("/api/v1/scans/" + scan_.id + "/scene.obj", customer());
  ASSERT_TRUE(obj);
  ASSERT_EQ(obj->status, 200);
  EXPECT_NE(obj->get_header_value("Content-Disposition").find("scene.obj"), std::string::npos);
  for (const char* line : {"mtllib scene.mtl\n", "o body\n", "o tight_trousers\n", "o t_shirt\n", "usemtl t_shirt\n"})
    EXPECT_NE(obj->body.find(line), std::string::npos) << line;
  auto mtl = client.Get("/api/v1/scans/" + scan_.id + "/scene.mtl", customer());
  ASSERT_TRUE(mtl);
  EXPECT_NE(mtl->body.find("newmtl tight_trousers\n"), std::string::npos) << mtl->body;
  // Its pattern's own colour again: fitted afresh, as any change but a colour is.
  auto plain = client.Patch(garments() + "/" + trousersId, customer(), R"({"colour": null})", "application/json");
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, 200) << plain->body;
  EXPECT_EQ(parse(plain)["garment"]["colour"], nullptr);
  EXPECT_EQ(parse(plain)["refitted"], json::array({shirtId}));

  // The trousers cannot go while the shirt is worn over them; the shirt can.
  auto refused = client.Delete(garments() + "/" + trousersId, customer());
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 409);
  EXPECT_TRUE(conformsToApi("DELETE", "/api/v1/scans/{id}/garments/{gid}", 409, refused->body));
  auto removed = client.Delete(garments() + "/" + shirtId, customer());
  ASSERT_TRUE(removed);
  EXPECT_EQ(removed->status, 200);
  EXPECT_TRUE(conformsToApi("DELETE", "/api/v1/scans/{id}/garments/{gid}", 200, removed->body));
  EXPECT_EQ(client.Get(garments() + "/" + shirtId, customer())->status, 404);
  EXPECT_TRUE(events_->waitFor([&](const ReceivedEvent& e) {
    return e.type == "garment" && e.data["id"] == shirtId && e.data["change"] == "deleted";
  }));
  EXPECT_EQ(readGlb(client.Get("/api/v1/scans/" + scan_.id + "/scene.glb", customer())->body).nodes.size(), 2u);

  // Deleting the scan takes its garments' files and rows with it.
  ASSERT_EQ(client.Delete("/api/v1/scans/" + scan_.id, customer())->status, 200);
  EXPECT_FALSE(fs::exists(dataFolder() / "scans" / scan_.id));
  EXPECT_EQ(rowsOfScan(scan_.id), 0u);
  EXPECT_TRUE(halfWritten().empty());
  EXPECT_EQ(daemon_->stop(SIGTERM), 0) << daemon_->log();
}

TEST_F(DaemonGarments, RefusesBadGarmentRequestsSayingWhatIsWrong) {
  struct Case {
    std::string body;
    int status;
    std::string names;  // in the message
  };
  for (const Case& c :
       std::vector<Case>{{R"({"pattern": "cape"})", 422, "unknown garment 'cape'"},
                         {R"({"pattern": "t_shirt", "params": {"ease": 500}})", 422, "ease"},
                         {R"({"pattern": "t_shirt", "params": {"pockets": 2}})", 422, "pockets"},
                         {R"({"pattern": "t_shirt", "strokes": {"hem": [[500, 1000], [600, 1001]]}})", 422, "misses"},
                         {R"({"pattern": "t_shirt", "over": "0123456789abcdef"})", 422, "0123456789abcdef"},
                         {R"({"pattern": "t_shirt", "params": {"ease": "wide"}})", 400, "params.ease"},
                         {R"({"pattern": "t_shirt", "strokes": {"hem": [1000]}})", 400, "strokes.hem"},
                         {R"({"params": {}})", 400, "pattern"},
                         {R"({"pattern": "t_shirt", "colour": "red"})", 400, "colour: must be \"#rrggbb\""},
                         {R"({"pattern": "t_shirt", "colour": "#12345g"})", 400, "colour"},
                         {R"({"pattern": "t_shirt", "colour": 7})", 400, "colour"},
                         {"{not json", 400, "not valid JSON at byte 3"}}) {
    auto r = post(c.body);
    ASSERT_TRUE(r) << c.body;
    EXPECT_EQ(r->status, c.status) << c.body << " -> " << r->body;
    EXPECT_NE(parse(r)["error"]["message"].get<std::string>().find(c.names), std::string::npos) << r->body;
  }
  httplib::Client client = daemon_->client();
  auto unknown = client.Get(garments() + "/0123456789abcdef", customer());
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}/garments/{gid}", 404, unknown->body));
  auto noScan = client.Post("/api/v1/scans/ffffffffffffffffffffffffffffffff/garments", authorization(kOperatorToken),
                            R"({"pattern": "t_shirt"})", "application/json");
  ASSERT_TRUE(noScan);
  EXPECT_EQ(noScan->status, 404);
  auto stranger = client.Get(garments(), authorization("not-a-token"));
  ASSERT_TRUE(stranger);
  EXPECT_EQ(stranger->status, 401);
  auto wrongMethod = client.Put(garments(), customer(), "{}", "application/json");
  ASSERT_TRUE(wrongMethod);
  EXPECT_EQ(wrongMethod->status, 405);
  EXPECT_EQ(wrongMethod->get_header_value("Allow"), "GET, POST");
  auto changePattern =
      client.Patch(garments() + "/0123456789abcdef", customer(), R"({"params": {"ease": 1}})", "application/json");
  ASSERT_TRUE(changePattern);
  EXPECT_EQ(changePattern->status, 404);
  EXPECT_EQ(daemon_->stop(SIGTERM), 0) << daemon_->log();
}

TEST_F(DaemonTest, GarmentsNeedAReadyScan) {
  auto daemon = start(settings("?timeout=back-mid:0"));
  ASSERT_TRUE(daemon->running()) << daemon->log();
  EventStream events(daemon->port());
  ASSERT_TRUE(events.open());
  const StartedScanResponse scan = postScan(*daemon);
  ASSERT_EQ(events.waitForScanEnd(scan.id)->data["state"], "failed");
  auto r = daemon->client().Post("/api/v1/scans/" + scan.id + "/garments", authorization(scan.token),
                                 R"({"pattern": "t_shirt"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 409);
  EXPECT_TRUE(conformsToApi("POST", "/api/v1/scans/{id}/garments", 409, r->body));
  auto scene = daemon->client().Get("/api/v1/scans/" + scan.id + "/scene.glb", authorization(scan.token));
  ASSERT_TRUE(scene);
  EXPECT_EQ(scene->status, 409);
  EXPECT_EQ(daemon->stop(SIGTERM), 0) << daemon->log();
}

// The garments' folders of a scan, each "<gid>.<revision>".
std::set<std::string> garmentFolders(const fs::path& scanFolder) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(scanFolder / "garments", ec))
    names.insert(entry.path().filename().string());
  return names;
}

TEST_F(DaemonGarments, AKillWhileGarmentsAreWrittenLeavesEachWholeAtOneRevision) {
  auto made = post(R"({"pattern": "t_shirt"})");
  ASSERT_TRUE(made);
  ASSERT_EQ(made->status, 201);
  const std::string id = parse(made)["id"];
  // Drags, one after another, and the daemon killed as soon as the first is done: the next is
  // being fitted or written then.
  std::thread drags([&] {
    httplib::Client client = daemon_->client();
    for (int ease = 21; ease < 40; ++ease)
      if (!client.Patch(garments() + "/" + id, customer(), "{\"params\": {\"ease\": " + std::to_string(ease) + "}}",
                        "application/json"))
        break;
  });
  ASSERT_TRUE(
      events_->waitFor([&](const ReceivedEvent& e) { return e.type == "garment" && e.data["change"] == "updated"; }));
  EXPECT_EQ(daemon_->stop(SIGKILL), 128 + SIGKILL);
  drags.join();
  events_.reset();
  // What else a kill can leave: a revision being staged, a revision written but not recorded.
  const fs::path scanFolder = dataFolder() / "scans" / scan_.id;
  fs::create_directories(scanFolder / "garments" / ("." + id + ".99.partial-1-2"));
  fs::create_directories(scanFolder / "garments" / (id + ".98"));

  auto daemon = start(settings());
  ASSERT_TRUE(daemon->running()) << daemon->log();
  auto garment = daemon->client().Get(garments() + "/" + id, customer());
  ASSERT_TRUE(garment);
  ASSERT_EQ(garment->status, 200) << garment->body;
  const int revision = parse(garment)["revision"];
  EXPECT_GE(revision, 2);
  EXPECT_EQ(garmentFolders(scanFolder), (std::set<std::string>{id + "." + std::to_string(revision)}))
      << "only the recorded revision is kept";
  EXPECT_TRUE(halfWritten().empty());
  auto glb = daemon->client().Get(garments() + "/" + id + ".glb", customer());
  ASSERT_TRUE(glb);
  EXPECT_EQ(glb->status, 200);
  EXPECT_EQ(readGlb(glb->body).nodes.at(0).name, "t_shirt");
  auto scene = daemon->client().Get("/api/v1/scans/" + scan_.id + "/scene.glb", customer());
  ASSERT_TRUE(scene);
  EXPECT_EQ(readGlb(scene->body).nodes.size(), 2u);
  EXPECT_EQ(daemon->stop(SIGTERM), 0) << daemon->log();
}

// A daemon with one ready customer scan, and a skirt's strokes drawn by hand round its body.
class DaemonSketches : public DaemonGarments {
 protected:
  void SetUp() override {
    DaemonGarments::SetUp();
    if (HasFatalFailure()) return;
    // Sealed in the data folder: opened as the daemon opens it.
    const TempFolder opened;
    ASSERT_TRUE(openSealedFolder(dataFolder(), scan_.id, "body", opened.path()));
    auto body = body::readSemanticBody(opened.path());
    ASSERT_TRUE(body) << body.error().message;
    auto levels = garment::bodyLevels(body->levels, body->measurements);
    ASSERT_TRUE(levels) << levels.error().message;
    auto form = garment::DressForm::create(body->surface, *levels);
    ASSERT_TRUE(form) << form.error().message;
    const auto skirt = garment::SketchCategory::Skirt;
    skirt_ = json::parse(garment::sketchToJson(handDrawn(skirt, intendedOutline(skirt, *form), 7)));
  }
  // A hand-drawn sketch, with each point's time and pressure, is tens of kilobytes: the station's
  // own limit (config/scanstation.toml) takes it, the fixture's usual one does not.
  DaemonSettings daemonSettings() const override {
    DaemonSettings s = settings();
    s.maxRequestBytes = 4 << 20;
    return s;
  }
  httplib::Result patch(const std::string& id, const std::string& body) const {
    auto r = daemon_->client().Patch(garments() + "/" + id, customer(), body, "application/json");
    EXPECT_TRUE(r && conformsToApi("PATCH", "/api/v1/scans/{id}/garments/{gid}", r->status, r->body))
        << (r ? r->body : "no response");
    return r;
  }

  json skirt_;
};

// The index of the outline's first curve in a role, and a move of its second control point 15 mm outward.
struct OutwardMove {
  std::size_t curve = 0;
  double x = 0, y = 0;
  std::string body() const {
    return "{\"moves\": [{\"curve\": " + std::to_string(curve) + ", \"point\": 1, \"to\": [" + std::to_string(x) +
           ", " + std::to_string(y) + "]}]}";
  }
};

OutwardMove outwardMove(const json& sketch) {
  const json& curves = sketch["curves"];
  for (std::size_t i = 0; i < curves.size(); ++i)
    if (curves[i]["role"] == "high_side" && curves[i]["controls"].size() > 1)
      return {i, curves[i]["controls"][1][0].get<double>() + 15, curves[i]["controls"][1][1].get<double>()};
  ADD_FAILURE() << "no high side with two control points: " << sketch.dump();
  return {};
}

void expectMoved(const json& garment, const OutwardMove& move) {
  const json& moved = garment["sketch"]["curves"][move.curve]["controls"][1];
  EXPECT_NEAR(moved[0].get<double>(), move.x, 0.01) << moved;
  EXPECT_NEAR(moved[1].get<double>(), move.y, 0.01) << moved;
}

TEST_F(DaemonSketches, ASkirtFromStrokesIsFittedShownEditedKeptOverARestartExportedAndDeleted) {
  auto made = post(json{{"strokes", skirt_}}.dump());
  ASSERT_TRUE(made);
  ASSERT_EQ(made->status, 201) << made->body;
  const json skirt = parse(made);
  const std::string id = skirt["id"];
  EXPECT_EQ(skirt["pattern"], "sketched_skirt");
  EXPECT_NEAR(skirt["params"]["tension"].get<double>(), 0.8, 1e-6) << "the default tension";
  EXPECT_DOUBLE_EQ(skirt["sketch"]["tension"].get<double>(), 0.8);
  EXPECT_EQ(skirt["params"]["density"], 2);
  EXPECT_EQ(skirt["sketch"]["category"], "skirt");
  ASSERT_GE(skirt["sketch"]["curves"].size(), 2u) << skirt.dump();
  for (const json& curve : skirt["sketch"]["curves"]) EXPECT_GE(curve["controls"].size(), 2u) << curve;
  EXPECT_TRUE(events_->waitFor([&](const ReceivedEvent& e) {
    return e.type == "garment" && e.data["id"] == id && e.data["change"] == "created";
  }));

  httplib::Client client = daemon_->client();
  auto one = client.Get(garments() + "/" + id, customer());
  ASSERT_TRUE(one);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}/garments/{gid}", one->status, one->body));
  EXPECT_EQ(parse(one)["sketch"], skirt["sketch"]);
  auto list = client.Get(garments(), customer());
  ASSERT_TRUE(list);
  EXPECT_TRUE(conformsToApi("GET", "/api/v1/scans/{id}/garments", list->status, list->body));
  EXPECT_EQ(parse(list)["garments"][0]["sketch"], skirt["sketch"]);
  auto glb = client.Get(garments() + "/" + id + ".glb", customer());
  ASSERT_TRUE(glb);
  ASSERT_EQ(glb->status, 200);
  ASSERT_TRUE(glb->body.starts_with("glTF"));
  EXPECT_EQ(readGlb(glb->body).nodes.at(0).name, "sketched_skirt");
  auto shirt = post(R"({"pattern": "t_shirt", "over": ")" + id + "\"}");
  ASSERT_TRUE(shirt);
  ASSERT_EQ(shirt->status, 201) << shirt->body;
  const std::string shirtId = parse(shirt)["id"];
  EXPECT_FALSE(parse(shirt).contains("sketch")) << "a pattern garment keeps its shape";
  auto scene = client.Get("/api/v1/scans/" + scan_.id + "/scene.glb", customer());
  ASSERT_TRUE(scene);
  ASSERT_EQ(scene->status, 200);
  std::vector<std::string> nodes;
  for (const auto& node : readGlb(scene->body).nodes) nodes.push_back(node.name);
  EXPECT_EQ(nodes, (std::vector<std::string>{"body", "sketched_skirt", "t_shirt"}));

  // A control point dragged outward: the skirt is fitted again from the edited outline, and the shirt over it.
  const OutwardMove move = outwardMove(skirt["sketch"]);
  auto moved = patch(id, move.body());
  ASSERT_TRUE(moved);
  ASSERT_EQ(moved->status, 200) << moved->body;
  EXPECT_EQ(parse(moved)["garment"]["revision"], 2);
  EXPECT_EQ(parse(moved)["refitted"], json::array({shirtId}));
  expectMoved(parse(moved)["garment"], move);
  EXPECT_TRUE(events_->waitFor([&](const ReceivedEvent& e) {
    return e.type == "garment" && e.data["id"] == id && e.data["change"] == "updated";
  }));

  // After a restart the outline comes from the garment's files: it is shown, and edited further.
  EXPECT_EQ(daemon_->stop(SIGTERM), 0) << daemon_->log();
  events_.reset();
  daemon_ = start(daemonSettings());
  ASSERT_TRUE(daemon_->running()) << daemon_->log();
  auto kept = daemon_->client().Get(garments() + "/" + id, customer());
  ASSERT_TRUE(kept);
  ASSERT_EQ(kept->status, 200) << kept->body;
  EXPECT_EQ(parse(kept)["sketch"], parse(moved)["garment"]["sketch"]);
  OutwardMove further = move;
  further.x += 10;
  auto again = patch(id, further.body());
  ASSERT_TRUE(again);
  ASSERT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(parse(again)["garment"]["revision"], 3);
  EXPECT_EQ(parse(again)["refitted"], json::array({shirtId}));
  expectMoved(parse(again)["garment"], further);

  // The dressed scene exported, then the scan deleted: nothing of it, sketch or shirt, is left.
  auto exported = daemon_->client().Get("/api/v1/scans/" + scan_.id + "/scene.obj", customer());
  ASSERT_TRUE(exported);
  EXPECT_EQ(exported->status, 200);
  EXPECT_NE(exported->body.find("o sketched_skirt\n"), std::string::npos);
  ASSERT_EQ(daemon_->client().Delete("/api/v1/scans/" + scan_.id, customer())->status, 200);
  EXPECT_FALSE(fs::exists(dataFolder() / "scans" / scan_.id));
  EXPECT_EQ(rowsOfScan(scan_.id), 0u);
  EXPECT_TRUE(halfWritten().empty());
  EXPECT_EQ(daemon_->stop(SIGTERM), 0) << daemon_->log();
}

TEST_F(DaemonSketches, RefusesBadSketchesAndChangesOfTheOtherKindSayingWhatIsWrong) {
  json wrongFormat = skirt_;
  wrongFormat["format"] = "svg";
  const std::string stringPoint = R"({"strokes": {"format": "scanstation-strokes", "version": 1, "category": "skirt",
                                                  "strokes": [{"points": [[0, 1000], ["a", 900]]}]}})";
  const std::string hugePoint = R"({"strokes": {"format": "scanstation-strokes", "version": 1, "category": "skirt",
                                                "strokes": [{"points": [[0, 1000], [1e999, 900]]}]}})";
  const std::string farPoint = R"({"strokes": {"format": "scanstation-strokes", "version": 1, "category": "skirt",
                                               "strokes": [{"points": [[0, 1000], [20000, 900]]}]}})";
  const std::string dot = R"({"strokes": {"format": "scanstation-strokes", "version": 1, "category": "skirt",
                                          "strokes": [{"points": [[0, 1000]]}]}})";
  struct Case {
    std::string body;
    int status;
    std::string names;  // in the message
  };
  for (const Case& c : std::vector<Case>{{R"({"strokes": 5})", 400, "strokes"},
                                         {R"({"strokes": [[0, 1000], [10, 900]]})", 400, "strokes"},
                                         {json{{"strokes", wrongFormat}}.dump(), 400, "format"},
                                         {stringPoint, 400, "strokes[0].points[1]"},
                                         {hugePoint, 400, "not valid JSON at byte"},
                                         {farPoint, 400, "strokes[0].points[1]: [20000, 900] is beyond"},
                                         {dot, 422, "strokes"},
                                         {json{{"strokes", skirt_}, {"tension", 2}}.dump(), 422, "tension"},
                                         {json{{"strokes", skirt_}, {"density", 7}}.dump(), 422, "density"},
                                         {json{{"strokes", skirt_}, {"moves", "up"}}.dump(), 400, "moves"},
                                         {R"({"pattern": "t_shirt", "tension": 0.5})", 422, "tension"},
                                         {R"({"over": "0123456789abcdef"})", 400, "pattern or strokes"}}) {
    auto r = post(c.body);
    ASSERT_TRUE(r) << c.body;
    EXPECT_EQ(r->status, c.status) << c.body << " -> " << r->body;
    EXPECT_NE(parse(r)["error"]["message"].get<std::string>().find(c.names), std::string::npos) << r->body;
  }

  auto shirt = post(R"({"pattern": "t_shirt"})");
  ASSERT_TRUE(shirt);
  ASSERT_EQ(shirt->status, 201) << shirt->body;
  auto movedShirt = patch(parse(shirt)["id"], R"({"moves": [{"curve": 0, "point": 0, "to": [0, 1000]}]})");
  ASSERT_TRUE(movedShirt);
  EXPECT_EQ(movedShirt->status, 422) << movedShirt->body;
  EXPECT_NE(movedShirt->body.find("moves"), std::string::npos) << movedShirt->body;

  auto skirt = post(json{{"strokes", skirt_}}.dump());
  ASSERT_TRUE(skirt);
  ASSERT_EQ(skirt->status, 201) << skirt->body;
  const std::string id = parse(skirt)["id"];
  for (const Case& c : std::vector<Case>{
           {R"({"params": {"ease": 3}})", 422, "params"},
           {R"({"strokes": {"hem": [[-150, 800], [150, 800]]}})", 422, "strokes"},
           {R"({"moves": [{"curve": 99, "point": 0, "to": [0, 900]}]})", 422, "curve 99"},
           {R"({"moves": [{"curve": 0, "point": 999, "to": [0, 900]}]})", 422, "point 999"},
           {R"({"moves": [{"curve": -1, "point": 0, "to": [0, 900]}]})", 400, "moves[0]"},
           {R"({"moves": [{"curve": 0, "point": 0, "to": [0]}]})", 400, "moves[0]"},
           {R"({"moves": [{"curve": 0, "point": 0, "to": [5000, 900]}]})", 422, "out of the body's reach"}}) {
    auto r = patch(id, c.body);
    ASSERT_TRUE(r) << c.body;
    EXPECT_EQ(r->status, c.status) << c.body << " -> " << r->body;
    EXPECT_NE(parse(r)["error"]["message"].get<std::string>().find(c.names), std::string::npos) << r->body;
  }
  auto still = daemon_->client().Get(garments() + "/" + id, customer());
  ASSERT_TRUE(still);
  EXPECT_EQ(parse(still)["revision"], 1) << "nothing refused changed the skirt";
  EXPECT_TRUE(daemon_->running());
  EXPECT_EQ(daemon_->stop(SIGTERM), 0) << daemon_->log();
}

}  // namespace
}  // namespace scanstation::test
