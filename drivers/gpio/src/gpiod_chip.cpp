// The GpioChip seam on libgpiod 1.6 (the v1 character-device API), the chip lookup and listing,
// and the factory that puts the seam and the station's lines together. libgpiod stays in here.

#include <gpiod.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "scanstation/drivers/gpio/gpio_chip.hpp"

namespace scanstation::gpio {
namespace {

std::string orEmpty(const char* text) { return text ? text : ""; }

// libgpiod reports failures in errno; a failure that left none still reads as one.
Errno lastError() { return errno != 0 ? errno : EIO; }

Microseconds toMicroseconds(const timespec& ts) {
  return Microseconds{static_cast<long long>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1'000};
}

GpioLineInfo infoOf(gpiod_line* line) {
  return {gpiod_line_offset(line), orEmpty(gpiod_line_name(line)), orEmpty(gpiod_line_consumer(line)),
          gpiod_line_direction(line) == GPIOD_LINE_DIRECTION_OUTPUT};
}

class GpiodChip final : public GpioChip {
 public:
  explicit GpiodChip(gpiod_chip* chip) : chip_(chip) {}
  ~GpiodChip() override { gpiod_chip_close(chip_); }  // releases every line requested
  GpiodChip(const GpiodChip&) = delete;
  GpiodChip& operator=(const GpiodChip&) = delete;

  std::string name() const override { return orEmpty(gpiod_chip_name(chip_)); }
  std::string label() const override { return orEmpty(gpiod_chip_label(chip_)); }

  SysResult<unsigned> findLine(const std::string& lineName) override {
    errno = 0;
    gpiod_line* line = gpiod_chip_find_line(chip_, lineName.c_str());
    if (!line) return std::unexpected(lastError());
    return gpiod_line_offset(line);
  }

  SysResult<GpioLineInfo> lineInfo(unsigned offset) override {
    auto line = lineAt(offset);
    if (!line) return std::unexpected(line.error());
    if (gpiod_line_update(*line) < 0) return std::unexpected(lastError());
    return infoOf(*line);
  }

  SysStatus requestOutput(unsigned offset, const std::string& consumer, bool high) override {
    return request(offset, [&](gpiod_line* line) { return gpiod_line_request_output(line, consumer.c_str(), high); });
  }

  SysResult<bool> readInput(unsigned offset, const std::string& consumer) override {
    if (auto requested =
            request(offset, [&](gpiod_line* line) { return gpiod_line_request_input(line, consumer.c_str()); });
        !requested)
      return std::unexpected(requested.error());
    gpiod_line* line = gpiod_chip_get_line(chip_, offset);
    const int value = gpiod_line_get_value(line);
    const Errno error = lastError();
    gpiod_line_release(line);
    if (value < 0) return std::unexpected(error);
    return value == 1;
  }

  SysStatus requestEdges(unsigned offset, const std::string& consumer, EdgeRequest edges) override {
    return request(offset, [&](gpiod_line* line) {
      return edges == EdgeRequest::Both ? gpiod_line_request_both_edges_events(line, consumer.c_str())
                                        : gpiod_line_request_rising_edge_events(line, consumer.c_str());
    });
  }

  SysStatus setValue(unsigned offset, bool high) override {
    auto line = lineAt(offset);
    if (!line) return std::unexpected(line.error());
    if (gpiod_line_set_value(*line, high ? 1 : 0) < 0) return std::unexpected(lastError());
    return {};
  }

  SysResult<bool> getValue(unsigned offset) override {
    auto line = lineAt(offset);
    if (!line) return std::unexpected(line.error());
    const int value = gpiod_line_get_value(*line);
    if (value < 0) return std::unexpected(lastError());
    return value == 1;
  }

  SysResult<std::vector<unsigned>> waitEdges(const std::vector<unsigned>& offsets, Microseconds timeout) override {
    if (offsets.size() > GPIOD_LINE_BULK_MAX_LINES) return std::unexpected(EINVAL);
    gpiod_line_bulk lines;
    gpiod_line_bulk_init(&lines);
    for (const unsigned offset : offsets) {
      auto line = lineAt(offset);
      if (!line) return std::unexpected(line.error());
      gpiod_line_bulk_add(&lines, *line);
    }
    const timespec wait{static_cast<time_t>(timeout.count() / 1'000'000),
                        static_cast<long>(timeout.count() % 1'000'000) * 1'000};
    gpiod_line_bulk ready;
    gpiod_line_bulk_init(&ready);
    errno = 0;
    const int waited = gpiod_line_event_wait_bulk(&lines, &wait, &ready);
    if (waited < 0) return std::unexpected(lastError());
    std::vector<unsigned> result;
    for (unsigned i = 0; waited > 0 && i < gpiod_line_bulk_num_lines(&ready); ++i)
      result.push_back(gpiod_line_offset(gpiod_line_bulk_get_line(&ready, i)));
    return result;
  }

  SysResult<std::vector<Edge>> readEdges(unsigned offset) override {
    auto line = lineAt(offset);
    if (!line) return std::unexpected(line.error());
    // One read takes what is pending, up to a batch; more waits for the next call.
    constexpr unsigned kBatch = 16;
    gpiod_line_event read[kBatch];
    errno = 0;
    const int count = gpiod_line_event_read_multiple(*line, read, kBatch);
    if (count < 0) return std::unexpected(lastError());
    std::vector<Edge> edges;
    for (int i = 0; i < count; ++i)
      edges.push_back({offset, read[i].event_type == GPIOD_LINE_EVENT_RISING_EDGE ? EdgeKind::Rising : EdgeKind::Falling,
                       toMicroseconds(read[i].ts)});
    return edges;
  }

 private:
  // libgpiod 1.6 asks the kernel for a line's info on every gpiod_chip_get_line(); the line
  // objects live as long as the chip, so each is got once (the edge wait would otherwise cost an
  // ioctl per line on every look at the safety lines).
  SysResult<gpiod_line*> lineAt(unsigned offset) {
    if (auto known = lines_.find(offset); known != lines_.end()) return known->second;
    errno = 0;
    gpiod_line* line = gpiod_chip_get_line(chip_, offset);
    if (!line) return std::unexpected(lastError());
    lines_.emplace(offset, line);
    return line;
  }

  template <typename Request>
  SysStatus request(unsigned offset, Request&& makeRequest) {
    auto line = lineAt(offset);
    if (!line) return std::unexpected(line.error());
    errno = 0;
    if (makeRequest(*line) < 0) return std::unexpected(lastError());
    return {};
  }

  gpiod_chip* chip_;
  std::map<unsigned, gpiod_line*> lines_;  // owned by chip_
};

// The names of /dev's GPIO chips, sorted. Not libgpiod's chip iterator: it lists /dev with
// scandir(), whose opendir() inside glibc is out of umockdev's reach, so an emulated chip would
// be missing (hardware-and-test-facts §3); a plain directory listing is the same on a real /dev.
SysResult<std::vector<std::string>> chipNames() {
  std::error_code error;
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", error)) {
    std::string name = entry.path().filename().string();
    if (name.starts_with("gpiochip")) names.push_back(std::move(name));
  }
  if (error) return std::unexpected(error.value());
  std::ranges::sort(names);
  return names;
}

// A path, a name under /dev, a number, or else a label (what gpiod_chip_open_lookup accepts).
SysResult<gpiod_chip*> openChip(const std::string& chip) {
  errno = 0;
  if (chip.starts_with('/')) {
    if (gpiod_chip* byPath = gpiod_chip_open(chip.c_str())) return byPath;
    return std::unexpected(lastError());
  }
  if (gpiod_chip* byName = gpiod_chip_open_by_name(chip.c_str())) return byName;
  if (!chip.empty() && std::ranges::all_of(chip, [](char c) { return c >= '0' && c <= '9'; })) {
    unsigned number = 0;
    const auto [end, error] = std::from_chars(chip.data(), chip.data() + chip.size(), number);
    if (error != std::errc() || end != chip.data() + chip.size()) return std::unexpected(ENOENT);
    if (gpiod_chip* byNumber = gpiod_chip_open_by_number(number)) return byNumber;
    return std::unexpected(lastError());
  }
  auto names = chipNames();
  if (!names) return std::unexpected(names.error());
  for (const auto& name : *names) {
    gpiod_chip* candidate = gpiod_chip_open_by_name(name.c_str());
    if (candidate && orEmpty(gpiod_chip_label(candidate)) == chip) return candidate;
    if (candidate) gpiod_chip_close(candidate);
  }
  return std::unexpected(ENOENT);
}

}  // namespace

SysResult<std::unique_ptr<GpioChip>> openGpiodChip(const std::string& chip) {
  auto opened = openChip(chip);
  if (!opened) return std::unexpected(opened.error());
  return std::make_unique<GpiodChip>(*opened);
}

}  // namespace scanstation::gpio

namespace scanstation {

Result<std::unique_ptr<StationLines>> openGpioStationLines(const StationLineNames& names, std::shared_ptr<Clock> clock) {
  auto chip = gpio::openGpiodChip(names.chip);
  if (!chip)
    return fail(chip.error() == ENOENT || chip.error() == ENODEV || chip.error() == ENOTTY ? ErrorCode::NotFound
                                                                                            : ErrorCode::Io,
                fmt::format("opening GPIO chip '{}' (looked up as a name, path, label and number): {}; "
                            "`gpiodetect` lists the chips and their labels",
                            names.chip, std::strerror(chip.error())));
  return gpio::openStationLines(std::move(*chip), names, std::move(clock));
}

Result<std::vector<GpioChipInfo>> listGpioChips() {
  auto names = gpio::chipNames();
  if (!names) return fail(ErrorCode::Io, fmt::format("listing the GPIO chips under /dev: {}", std::strerror(names.error())));
  std::vector<GpioChipInfo> result;
  // A chip that cannot be read is listed with the reason; it does not hide the others.
  for (const auto& name : *names) {
    const std::string path = "/dev/" + name;
    errno = 0;
    gpiod_chip* chip = gpiod_chip_open(path.c_str());
    if (!chip) {
      result.push_back({name, "", path, {}, fmt::format("cannot open it: {}", std::strerror(gpio::lastError()))});
      continue;
    }
    GpioChipInfo info{name, gpio::orEmpty(gpiod_chip_label(chip)), path, {}, ""};
    for (unsigned offset = 0; offset < gpiod_chip_num_lines(chip); ++offset) {
      errno = 0;
      gpiod_line* line = gpiod_chip_get_line(chip, offset);
      if (!line) {
        info.problem = fmt::format("cannot read line {}: {}", offset, std::strerror(gpio::lastError()));
        break;
      }
      info.lines.push_back(gpio::infoOf(line));
    }
    gpiod_chip_close(chip);
    result.push_back(std::move(info));
  }
  return result;
}

}  // namespace scanstation
