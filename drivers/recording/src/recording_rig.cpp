#include "scanstation/drivers/recording/recording_rig.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>

#include "scanstation/common/logging.hpp"
#include "scanstation/drivers/recording/recording_frames.hpp"

namespace scanstation {
namespace {

std::shared_ptr<spdlog::logger> log() {
  static const auto logger_ = logger("recording-rig");
  return logger_;
}

}  // namespace

std::unique_ptr<RecordingRig> RecordingRig::create(std::unique_ptr<Rig> inner, std::filesystem::path fieldFolder,
                                                   std::shared_ptr<Clock> clock) {
  return std::unique_ptr<RecordingRig>(new RecordingRig(std::move(inner), std::move(fieldFolder), std::move(clock)));
}

RecordingRig::RecordingRig(std::unique_ptr<Rig> inner, std::filesystem::path fieldFolder, std::shared_ptr<Clock> clock)
    : Rig(inner->definition(), std::move(clock)), inner_(std::move(inner)), fieldFolder_(std::move(fieldFolder)) {}

RecordingRig::~RecordingRig() { close(); }

std::vector<std::filesystem::path> RecordingRig::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

// field-YYYYMMDD-HHMMSS (UTC), with -2, -3 ... where a second session began in the same second.
std::filesystem::path RecordingRig::nextFolder() const {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "field-%Y%m%d-%H%M%S", &utc);
  std::filesystem::path folder = fieldFolder_ / stamp;
  for (int n = 2; std::filesystem::exists(folder); ++n) folder = fieldFolder_ / (std::string(stamp) + "-" + std::to_string(n));
  return folder;
}

Status RecordingRig::doOpen() {
  std::error_code error;
  std::filesystem::create_directories(fieldFolder_, error);
  if (error) return fail(ErrorCode::Io, "field recordings folder " + fieldFolder_.string() + ": " + error.message());
  writing_ = nextFolder();
  auto writer = RecordingWriter::create(writing_, definition(), "scanstation field recording");
  if (!writer) return fail(writer.error());
  writer_.emplace(std::move(*writer));
  groupsCaptured_ = 0;
  failed_ = false;
  // What happened in the booth goes into the manifest with the frames.
  inner_->setEventHandler([this](const RigEvent& event) {
    {
      std::lock_guard lock(mutex_);
      if (writer_) writer_->addEvent(toRecordedEvent(event));
    }
    emit(event);
  });
  if (auto ok = inner_->open(); !ok) {
    writer_.reset();
    return ok;
  }
  return {};
}

Result<std::vector<HeadInfo>> RecordingRig::doHeads() { return inner_->heads(); }

Status RecordingRig::doConfigure(const RigConfiguration& configuration) { return inner_->configure(configuration); }

Status RecordingRig::doCapture(std::size_t group, const std::vector<std::string>&, const FrameSink& deliver) {
  std::vector<Frame> copies;
  auto report = inner_->capture(group, [&](Frame&& frame) -> Status {
    if (!failed_) copies.push_back(frame);
    return deliver(std::move(frame));
  });
  if (!report) {
    failed_ = true;  // a scan that failed does not replay: it is not kept
    return fail(report.error());
  }
  if (failed_) return {};
  if (auto written = addFrames(*writer_, copies); !written) {
    // The scan itself is fine; only its copy is lost, and no more time is spent on it.
    log()->error("field recording {} given up: {}", writing_.string(), written.error().message);
    failed_ = true;
    return {};
  }
  ++groupsCaptured_;
  return {};
}

void RecordingRig::doAbort() { inner_->abort(); }

void RecordingRig::doClose() {
  // close() holds this rig's lock: an event forwarded from here on would wait on it forever.
  inner_->setEventHandler({});
  inner_->close();
  std::lock_guard lock(mutex_);
  if (!writer_) return;
  // A group whose heads were all missing never reaches doCapture; the recording's writer
  // checks that each head it has is complete.
  if (!failed_ && groupsCaptured_ > 0) {
    if (auto ok = writer_->finish(); ok) {
      written_.push_back(writing_);
      log()->info("field recording {} written", writing_.string());
    } else {
      log()->warn("field recording {}: {}", writing_.string(), ok.error().message);
    }
  }
  writer_.reset();
}

}  // namespace scanstation
