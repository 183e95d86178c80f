#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  using namespace scanstation::cli;
  CLI::App app{"scanstation: the scan station's command-line tool. Every stage of the pipeline runs alone on files."};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "log progress (to stderr)");

  SynthArguments synth;
  auto* synthCommand = app.add_subcommand("synth", "render a recording of a body mesh as the rig would capture it");
  synthCommand->add_option("--body", synth.body, "body mesh (OBJ, millimetres, standing on Y = 0, facing +Z)")->required();
  synthCommand->add_option("--rig", synth.rig, "rig definition (config/rigs/*.toml)")->required();
  synthCommand->add_option("--out", synth.out, "new recording folder (must not exist)")->required();
  synthCommand->add_option("--seed", synth.seed, "noise seed: the same seed gives the same recording");
  synthCommand->add_option("--noise", synth.noise, "camera read noise, in 8-bit levels (0: no noise at all)")
      ->check(CLI::Range(0.0, 50.0));
  synthCommand->add_option("--drop-head", synth.dropHeads, "a head that delivers nothing (repeatable)");
  synthCommand->add_flag("--dark-band", synth.darkBand, "dark underwear at the hips (low reflectance)");
  synthCommand->add_option("--threads", synth.threads, "worker threads (default: one per core)");

  CaptureArguments capture;
  auto* captureCommand = app.add_subcommand("capture", "record what a rig delivers into a new recording");
  captureCommand->add_option("--rig", capture.rig,
                             "rig address: sim:RECORDING[?pace=real&disconnect=HEAD:K&...], or hardware:STATION_WIRING (config/stations/*.toml)")
      ->required();
  captureCommand->add_option("--out", capture.out, "new recording folder (must not exist)")->required();
  captureCommand->add_option("--frame-timeout-ms", capture.frameTimeoutMs, "longest wait for one frame")
      ->check(CLI::Range(1, 60000));

  DevicesArguments devices;
  auto* devicesCommand = app.add_subcommand("devices", "list the cameras, head controllers and GPIO lines present, and the heads they belong to");
  devicesCommand->add_option("wiring", devices.wiring, "station wiring (config/stations/*.toml)")->required();

  SelftestArguments selftest;
  auto* selftestCommand =
      app.add_subcommand("selftest", "check every head of the real rig: identify, temperature, a dark and a lit frame");
  selftestCommand->add_option("wiring", selftest.wiring, "station wiring (config/stations/*.toml)")->required();
  selftestCommand->add_option("--frame-timeout-ms", selftest.frameTimeoutMs, "longest wait for one frame")
      ->check(CLI::Range(1, 60000));

  ProcessArguments process;
  auto* processCommand = app.add_subcommand("process", "turn a recording's frames into one clean body cloud (cloud.ply, report.json)");
  processCommand->add_option("recording", process.recording, "recording folder")->required();
  processCommand->add_option("--out", process.out, "new output folder (must not exist)")->required();

  BodyArguments body;
  auto* bodyCommand = app.add_subcommand("body", "build the semantic body of a cloud or a mesh (body.ply, semantic.json, measurements.json)");
  bodyCommand->add_option("input", body.input, "cloud.ply from `process`, or a body mesh (OBJ) with --from-mesh")->required();
  bodyCommand->add_option("--out", body.out, "new output folder (must not exist)")->required();
  bodyCommand->add_flag("--from-mesh", body.fromMesh, "the input is a closed body mesh (OBJ), not a scan");
  bodyCommand->add_option("--lod", body.lodFile, "level of detail (TOML, see config/body-lod.toml)");
  bodyCommand->add_option("--spacing", body.spacing, "distance between sections, mm")->check(CLI::Range(1.0, 50.0));
  bodyCommand->add_option("--max-deviation", body.maxDeviation, "largest distance of the mesh from the sections, mm");
  bodyCommand->add_option("--sector", body.sectors, "sector angle of a part, PART=DEGREES (repeatable; e.g. torso=18)");
  bodyCommand->add_option("--tolerance", body.tolerances, "sampling tolerance of a part, PART=TAU (repeatable; e.g. arms=0.2)");
  bodyCommand->add_option("--threads", body.threads, "worker threads (default: one per core)");

  GarmentsArguments garments;
  auto* garmentsCommand = app.add_subcommand("garments", "list the garment library with each garment's parameters, defaults and ranges");
  garmentsCommand->add_option("--body", garments.body, "a body folder: the defaults and ranges on that body");

  DressArguments dress;
  auto* dressCommand = app.add_subcommand("dress", "fit a library garment on a body (garment.ply, garment.json)");
  dressCommand->add_option("body", dress.body, "body folder from `body`")->required();
  dressCommand->add_option("--garment", dress.garment, "the garment's name (see `garments`)")->required();
  dressCommand->add_option("--param", dress.parameters, "a parameter, NAME=VALUE (repeatable; e.g. ease=25)");
  dressCommand->add_option("--stroke", dress.strokes, "an edge set by a level stroke on the body, EDGE=X,Y:X,Y... in front-view mm (repeatable)");
  dressCommand->add_option("--layer-over", dress.layerOver, "a garment folder from `dress`: the new garment is worn over it");
  dressCommand->add_option("--out", dress.out, "new output folder (must not exist)")->required();

  SketchArguments sketch;
  auto* sketchCommand = app.add_subcommand("sketch", "a garment from its sketched front-view outline, or an edit of one (garment.ply, garment.json, scene)");
  sketchCommand->add_option("body", sketch.body, "body folder from `body`")->required();
  auto* strokesOption = sketchCommand->add_option("--strokes", sketch.strokes, "strokes document (JSON, format scanstation-strokes)");
  auto* editOption = sketchCommand->add_option("--edit", sketch.edit, "a sketched garment's folder, to change by --move");
  strokesOption->excludes(editOption);
  sketchCommand->add_option("--move", sketch.moves, "a control point moved, CURVE:INDEX=X,Y in front-view mm (repeatable; with --edit)")->needs(editOption);
  sketchCommand->add_option("--tension", sketch.tension, "how taut the garment spans the body's hollows, 0 to 1 (default 0.8)")->check(CLI::Range(0.0, 1.0));
  sketchCommand->add_option("--density", sketch.density, "levels of subdivision of the refined garment")->check(CLI::Range(0, 3));
  sketchCommand->add_option("--layer-over", sketch.layerOver, "a garment folder: the new garment is worn over it");
  sketchCommand->add_option("--out", sketch.out, "new output folder (must not exist)")->required();

  InspectArguments inspect;
  auto* inspectCommand = app.add_subcommand("inspect", "validate a recording (or a rig definition) and summarise it");
  inspectCommand->add_option("path", inspect.path, "recording folder, or rig definition (.toml)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  // Without -v only the command's own one-line result or error reaches the terminal.
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::err);
  if (*synthCommand) return runSynth(synth);
  if (*captureCommand) return runCapture(capture);
  if (*devicesCommand) return runDevices(devices);
  if (*selftestCommand) return runSelftest(selftest);
  if (*processCommand) return runProcess(process);
  if (*bodyCommand) return runBody(body);
  if (*garmentsCommand) return runGarments(garments);
  if (*dressCommand) return runDress(dress);
  if (*sketchCommand) return runSketch(sketch);
  return runInspect(inspect);
}
