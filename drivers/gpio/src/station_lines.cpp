// The station's lines on top of a GpioChip: which line plays which part, the safety state and
// its debouncing, the trigger pulse, the lamps, and the messages an installer reads.

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "scanstation/drivers/gpio/gpio_chip.hpp"

namespace scanstation::gpio {
namespace {

std::string chipDescription(const GpioChip& chip) { return fmt::format("{} ({})", chip.name(), chip.label()); }

// A line found on the chip, with the part it plays, for messages.
struct NamedLine {
  std::string name;
  std::string role;  // "trigger", "door interlock", "strobe of head front-mid"...
  unsigned offset = 0;
};

Result<NamedLine> findLine(GpioChip& chip, const std::string& name, std::string role) {
  auto offset = chip.findLine(name);
  if (!offset) {
    if (offset.error() == ENOENT)
      return fail(ErrorCode::NotFound,
                  fmt::format("GPIO line '{}' ({}) not found on chip {}: check the wiring file's line names "
                              "against `gpioinfo {}`",
                              name, role, chipDescription(chip), chip.name()));
    return fail(ErrorCode::Io, fmt::format("looking up GPIO line '{}' ({}) on chip {}: {}", name, role,
                                           chipDescription(chip), std::strerror(offset.error())));
  }
  return NamedLine{name, std::move(role), *offset};
}

// EBUSY means another program holds the line: name it, from the line's info.
Error requestError(GpioChip& chip, const NamedLine& line, std::string_view request, Errno error) {
  if (error == EBUSY) {
    const auto info = chip.lineInfo(line.offset);
    const std::string holder = info && !info->consumer.empty() ? fmt::format("'{}'", info->consumer) : "an unnamed consumer";
    return Error{ErrorCode::Io,
                 fmt::format("GPIO line '{}' ({}) on chip {} is busy: {} holds it; stop that program "
                             "(`gpioinfo {}` shows the holder of each line)",
                             line.name, line.role, chipDescription(chip), holder, chip.name())};
  }
  return Error{ErrorCode::Io, fmt::format("requesting GPIO line '{}' ({}) on chip {} {}: {}", line.name, line.role,
                                          chipDescription(chip), request, std::strerror(error))};
}

// One normally-closed safety circuit: HIGH while safe, LOW when open (docs/drivers/gpio-lines.md).
struct SafetyLine {
  NamedLine line;
  bool reportedOpen = false;               // the debounced state, what callers see
  std::optional<Microseconds> closedSince;  // a close not yet settled: the rising edge's time
};

struct StrobeLine {
  NamedLine line;
  std::string headId;
};

class GpioStationLines final : public StationLines {
 public:
  GpioStationLines(std::unique_ptr<GpioChip> chip, std::shared_ptr<Clock> clock, Microseconds closeSettle)
      : chip_(std::move(chip)), clock_(std::move(clock)), closeSettle_(closeSettle) {}

  Status open(const StationLineNames& names) {
    auto trigger = findLine(*chip_, names.trigger, "trigger");
    if (!trigger) return fail(trigger.error());
    trigger_ = std::move(*trigger);
    const std::array<std::pair<const std::string*, const char*>, 3> lamps{
        {{&names.lampIdle, "idle lamp"}, {&names.lampCapturing, "capturing lamp"}, {&names.lampFault, "fault lamp"}}};
    for (std::size_t i = 0; i < lamps.size(); ++i) {
      auto lamp = findLine(*chip_, *lamps[i].first, lamps[i].second);
      if (!lamp) return fail(lamp.error());
      lamps_[i] = std::move(*lamp);
    }
    for (const auto& [name, role] : {std::pair{&names.doorInterlock, "door interlock"},
                                     std::pair{&names.emergencyStop, "emergency stop"}}) {
      auto safety = findLine(*chip_, *name, role);
      if (!safety) return fail(safety.error());
      safety_.push_back(SafetyLine{std::move(*safety), false, std::nullopt});
    }
    for (const auto& [headId, name] : names.strobes) {
      auto strobe = findLine(*chip_, name, fmt::format("camera strobe of head {}", headId));
      if (!strobe) return fail(strobe.error());
      strobes_.push_back(StrobeLine{std::move(*strobe), headId});
    }

    // Every line is found before any is requested, so a wrong name holds nothing.
    for (const NamedLine* output : {&trigger_, &lamps_[0], &lamps_[1], &lamps_[2]})
      if (auto requested = chip_->requestOutput(output->offset, names.consumer, false); !requested)
        return fail(requestError(*chip_, *output, "as an output", requested.error()));
    for (auto& safety : safety_)
      if (auto requested = requestSafety(safety, names.consumer); !requested) return requested;
    for (const auto& strobe : strobes_)
      if (auto requested = chip_->requestEdges(strobe.line.offset, names.consumer, EdgeRequest::Rising); !requested)
        return fail(requestError(*chip_, strobe.line, "for rising edges", requested.error()));
    for (const auto& safety : safety_) edgeLines_.push_back(safety.line.offset);
    for (const auto& strobe : strobes_) edgeLines_.push_back(strobe.line.offset);
    return {};
  }

  Status pulseTrigger(Microseconds width) override {
    if (width <= Microseconds::zero())
      return fail(ErrorCode::InvalidInput,
                  fmt::format("trigger pulse of {} us on GPIO line '{}': the width must be positive", width.count(),
                              trigger_.name));
    if (auto high = chip_->setValue(trigger_.offset, true); !high)
      return fail(ErrorCode::Io, fmt::format("setting the trigger line '{}' on chip {} high: {}", trigger_.name,
                                             chipDescription(*chip_), std::strerror(high.error())));
    clock_->sleepUntil(clock_->now() + width);
    if (auto low = chip_->setValue(trigger_.offset, false); !low)
      return fail(ErrorCode::Io, fmt::format("setting the trigger line '{}' on chip {} low again after the pulse "
                                             "(it may be left high): {}",
                                             trigger_.name, chipDescription(*chip_), std::strerror(low.error())));
    return {};
  }

  Status setLamp(Lamp lamp) override {
    const auto lit = static_cast<std::size_t>(lamp);
    // The others go out first, so that two are never lit at once.
    for (std::size_t i = 0; i < lamps_.size(); ++i)
      if (i != lit)
        if (auto set = setLampLine(lamps_[i], false); !set) return set;
    return setLampLine(lamps_[lit], true);
  }

  Result<bool> safetyOpen() override {
    // Edges the kernel holds but nobody has read yet count: collect them (kept for events()).
    if (auto collected = collect(Microseconds::zero()); !collected) return fail(collected.error());
    return std::ranges::any_of(safety_, &SafetyLine::reportedOpen);
  }

  Result<std::vector<LineEvent>> events(Microseconds timeout) override {
    const auto deadline = clock_->now() + timeout;
    while (pending_.empty()) {
      const auto now = clock_->now();
      const auto waitUntil = std::min(deadline, nextSettle().value_or(deadline));
      if (auto collected = collect(std::max(Microseconds::zero(), waitUntil - now)); !collected)
        return fail(collected.error());
      if (clock_->now() >= deadline) break;
    }
    std::ranges::stable_sort(pending_, {}, &LineEvent::timestamp);
    return std::exchange(pending_, {});
  }

 private:
  // The initial state comes from an input read; then the line is requested for edges. Where
  // the kernel also answers a read on the edge request (a real chip does), that read closes
  // the window between the two; where it does not (umockdev's emulated chip), the first read
  // stands.
  Status requestSafety(SafetyLine& safety, const std::string& consumer) {
    auto level = chip_->readInput(safety.line.offset, consumer);
    if (!level) return fail(requestError(*chip_, safety.line, "as an input", level.error()));
    if (auto requested = chip_->requestEdges(safety.line.offset, consumer, EdgeRequest::Both); !requested)
      return fail(requestError(*chip_, safety.line, "for both edges", requested.error()));
    if (auto now = chip_->getValue(safety.line.offset)) level = *now;
    safety.reportedOpen = !*level;  // LOW is open
    return {};
  }

  Status setLampLine(const NamedLine& lamp, bool on) {
    if (auto set = chip_->setValue(lamp.offset, on); !set)
      return fail(ErrorCode::Io, fmt::format("switching the {} (GPIO line '{}' on chip {}) {}: {}", lamp.role,
                                             lamp.name, chipDescription(*chip_), on ? "on" : "off",
                                             std::strerror(set.error())));
    return {};
  }

  // One wait on every edge line, then every pending edge read, in time order, into pending_.
  Status collect(Microseconds wait) {
    auto ready = chip_->waitEdges(edgeLines_, wait);
    if (!ready)
      return fail(ErrorCode::Io, fmt::format("waiting for edges on the safety and strobe lines of chip {}: {}",
                                             chipDescription(*chip_), std::strerror(ready.error())));
    std::vector<Edge> edges;
    for (const unsigned offset : *ready) {
      auto read = chip_->readEdges(offset);
      if (!read)
        return fail(ErrorCode::Io, fmt::format("reading the edges of GPIO line {} on chip {}: {}", lineName(offset),
                                               chipDescription(*chip_), std::strerror(read.error())));
      edges.insert(edges.end(), read->begin(), read->end());
    }
    std::ranges::stable_sort(edges, {}, &Edge::timestamp);
    for (const auto& edge : edges) apply(edge);
    confirmSettledCloses();
    return {};
  }

  void apply(const Edge& edge) {
    for (auto& safety : safety_)
      if (safety.line.offset == edge.offset) return applySafety(safety, edge);
    for (const auto& strobe : strobes_)
      if (strobe.line.offset == edge.offset && edge.kind == EdgeKind::Rising)
        pending_.push_back({LineEvent::Kind::Strobe, strobe.line.name, strobe.headId, edge.timestamp});
  }

  // Opening is reported at its first edge; a close waits until it has settled, and any opening
  // edge meanwhile cancels it, so a bouncing contact gives one SafetyOpened and, once it has
  // stayed closed, one SafetyClosed.
  void applySafety(SafetyLine& safety, const Edge& edge) {
    if (edge.kind == EdgeKind::Falling) {
      safety.closedSince.reset();
      if (!safety.reportedOpen) {
        safety.reportedOpen = true;
        pending_.push_back({LineEvent::Kind::SafetyOpened, safety.line.name, {}, edge.timestamp});
      }
    } else if (safety.reportedOpen) {
      safety.closedSince = edge.timestamp;
    }
  }

  void confirmSettledCloses() {
    const auto now = clock_->now();
    for (auto& safety : safety_)
      if (safety.closedSince && now >= *safety.closedSince + closeSettle_) {
        safety.reportedOpen = false;
        pending_.push_back({LineEvent::Kind::SafetyClosed, safety.line.name, {}, *safety.closedSince});
        safety.closedSince.reset();
      }
  }

  std::optional<Microseconds> nextSettle() const {
    std::optional<Microseconds> next;
    for (const auto& safety : safety_)
      if (safety.closedSince) next = std::min(next.value_or(Microseconds::max()), *safety.closedSince + closeSettle_);
    return next;
  }

  std::string lineName(unsigned offset) const {
    for (const auto& safety : safety_)
      if (safety.line.offset == offset) return fmt::format("'{}'", safety.line.name);
    for (const auto& strobe : strobes_)
      if (strobe.line.offset == offset) return fmt::format("'{}'", strobe.line.name);
    return fmt::format("at offset {}", offset);
  }

  std::unique_ptr<GpioChip> chip_;
  std::shared_ptr<Clock> clock_;
  Microseconds closeSettle_;
  NamedLine trigger_;
  std::array<NamedLine, 3> lamps_;  // in Lamp's order
  std::vector<SafetyLine> safety_;
  std::vector<StrobeLine> strobes_;
  std::vector<unsigned> edgeLines_;  // the safety lines, then the strobes: never empty
  std::vector<LineEvent> pending_;   // collected, not yet returned by events()
};

}  // namespace

Result<std::unique_ptr<StationLines>> openStationLines(std::unique_ptr<GpioChip> chip, const StationLineNames& names,
                                                       std::shared_ptr<Clock> clock) {
  auto lines = std::make_unique<GpioStationLines>(std::move(chip), std::move(clock), names.closeSettle);
  if (auto opened = lines->open(names); !opened) return fail(opened.error());
  return lines;
}

}  // namespace scanstation::gpio
