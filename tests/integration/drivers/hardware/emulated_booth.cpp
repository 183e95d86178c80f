#include "emulated_booth.hpp"

namespace scanstation::testing {

Result<std::unique_ptr<EmulatedBooth>> EmulatedBooth::create(const StationWiring& wiring, const Recording& recording) {
  std::unique_ptr<EmulatedBooth> booth(new EmulatedBooth);
  booth->wiring_ = &wiring;
  booth->testbed_ = umockdev_testbed_new();
  const StationLineNames& lines = wiring.lines;
  std::vector<std::string> names = {lines.trigger,  lines.doorInterlock, lines.emergencyStop,
                                    lines.lampIdle, lines.lampCapturing, lines.lampFault};
  for (const HeadWiring& head : wiring.heads) names.push_back(head.strobe);
  booth->board_ = std::make_unique<EmulatedGpioChip>(booth->testbed_, "gpiochip0", lines.chip, names);

  for (std::size_t i = 0; i < wiring.heads.size(); ++i) {
    const HeadWiring& head = wiring.heads[i];
    const Head& rigHead = *wiring.rig.findHead(head.headId);
    if (const HeadRecording* recorded = recording.manifest().findHead(head.headId)) {
      for (std::size_t f = 0; f < recorded->frames.size(); ++f) {
        auto frame = recording.loadFrame(*recorded, f);
        if (!frame) return fail(frame.error());
        booth->frames_[head.headId].push_back(std::move(*frame));
      }
    }
    emulated::HeadControllerSpec controller;
    controller.serial = rigHead.serial;
    controller.deviceNumber = int(i) + 2;
    controller.patternCount = wiring.rig.patterns.frameCount();
    controller.projectorWidth = rigHead.projector.model.width;
    controller.projectorHeight = rigHead.projector.model.height;
    auto added = emulated::EmulatedHeadController::add(booth->testbed_, controller);
    if (!added) return fail(added.error());
    booth->controllerEpochs_[head.headId] = SteadyClock().now();
    booth->controllers_[head.headId] = std::move(*added);

    EmulatedCameraSpec spec;
    spec.index = int(i);
    spec.serial = head.camera;
    spec.sizes = {{rigHead.camera.model.width, rigHead.camera.model.height}};
    auto camera = EmulatedCamera::attach(booth->testbed_, spec);
    if (!camera) return fail(camera.error());
    EmulatedBooth* self = booth.get();
    const std::string id = head.headId;
    (*camera)->setFrameSource([self, id, width = rigHead.camera.model.width, height = rigHead.camera.model.height](std::uint32_t) {
      const auto shown = self->controllers_.at(id)->projector();
      const auto frames = self->frames_.find(id);
      if (shown.intensityPerMille == 0 || frames == self->frames_.end() || std::size_t(shown.pattern) >= frames->second.size())
        return GrayImage(width, height, 0);
      return frames->second[std::size_t(shown.pattern)];
    });
    (*camera)->connectTrigger([self] { return self->triggerPulses(); });
    booth->cameras_[head.headId] = std::move(*camera);
  }
  return booth;
}

EmulatedBooth::~EmulatedBooth() {
  cameras_.clear();
  controllers_.clear();
  board_.reset();
  if (testbed_ != nullptr) g_object_unref(testbed_);
}

std::uint32_t EmulatedBooth::triggerPulses() const {
  std::uint32_t rising = 0;
  bool high = false;
  for (const LevelChange& change : board_->history(wiring_->lines.trigger)) {
    if (change.high && !high) ++rising;
    high = change.high;
  }
  return rising;
}

}  // namespace scanstation::testing
