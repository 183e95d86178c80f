#include "usbmon_trace.hpp"

#include <charconv>
#include <sstream>

namespace scanstation::emulated {
namespace {

using Bytes = std::vector<std::uint8_t>;

constexpr std::uint8_t kTypeInterrupt = 1;  // usbmon's transfer types
constexpr std::uint8_t kTypeControl = 2;
constexpr std::int32_t kStall = -32;  // -EPIPE
constexpr std::uint32_t kLinkTypeUsbLinuxMmapped = 220;

// One usbmon event: the 64-byte mmapped header (linux Documentation/usb/usbmon.rst) and its data.
struct Packet {
  std::uint64_t id = 0;
  char event = 'S';
  std::uint8_t transferType = 0;
  std::uint8_t endpoint = 0;
  bool hasSetup = false;
  Bytes setup = Bytes(8, 0);
  std::int32_t status = 0;
  std::uint32_t urbLength = 0;
  Bytes data;
};

void put(Bytes& out, std::uint64_t value, int size) {
  for (int i = 0; i < size; ++i) out.push_back(static_cast<std::uint8_t>((value >> (8 * i)) & 0xFF));
}

void writePacket(Bytes& out, const Packet& packet, int bus, int device, std::uint32_t timeUs) {
  Bytes header;
  put(header, packet.id, 8);
  header.push_back(static_cast<std::uint8_t>(packet.event));
  header.push_back(packet.transferType);
  header.push_back(packet.endpoint);
  header.push_back(static_cast<std::uint8_t>(device));
  put(header, static_cast<std::uint64_t>(bus), 2);
  header.push_back(packet.hasSetup ? 0 : '-');                 // setup flag: 0 = setup present
  header.push_back(packet.data.empty() ? '<' : 0);              // data flag: 0 = data present
  put(header, timeUs / 1'000'000, 8);                           // ts_sec
  put(header, timeUs % 1'000'000, 4);                           // ts_usec
  put(header, static_cast<std::uint32_t>(packet.status), 4);
  put(header, packet.urbLength, 4);
  put(header, packet.data.size(), 4);
  header.insert(header.end(), packet.setup.begin(), packet.setup.end());
  put(header, 0, 4);  // interval
  put(header, 0, 4);  // start frame
  put(header, 0, 4);  // transfer flags
  put(header, 0, 4);  // iso descriptors
  const std::size_t length = header.size() + packet.data.size();
  put(out, timeUs / 1'000'000, 4);  // pcap record header
  put(out, timeUs % 1'000'000, 4);
  put(out, length, 4);
  put(out, length, 4);
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), packet.data.begin(), packet.data.end());
}

// A whole word as a hex number no larger than `max`.
bool parseHex(const std::string& word, unsigned long max, unsigned long& value) {
  const char* end = word.data() + word.size();
  const auto [stop, error] = std::from_chars(word.data(), end, value, 16);
  return error == std::errc() && stop == end && value <= max;
}

struct LineReader {
  std::istringstream words;
  bool hex(unsigned long& value, unsigned long max) {
    std::string word;
    return (words >> word) && parseHex(word, max, value);
  }
  bool arrow() {
    std::string word;
    return (words >> word) && word == "->";
  }
  // The rest of the line: "ok", "stall" or bytes.
  bool outcome(std::int32_t& status, Bytes& bytes) {
    std::string word;
    while (words >> word) {
      if (word == "ok") continue;
      if (word == "stall") {
        status = kStall;
        continue;
      }
      unsigned long value = 0;
      if (!parseHex(word, 0xFF, value)) return false;
      bytes.push_back(static_cast<std::uint8_t>(value));
    }
    return true;
  }
};

}  // namespace

Result<Bytes> usbmonCaptureFromTrace(const std::string& traceText, int busNumber, int deviceNumber) {
  Bytes out;
  put(out, 0xA1B2C3D4, 4);  // pcap file header, microsecond timestamps
  put(out, 2, 2);
  put(out, 4, 2);
  put(out, 0, 4);
  put(out, 0, 4);
  put(out, 65535, 4);
  put(out, kLinkTypeUsbLinuxMmapped, 4);

  std::istringstream lines(traceText);
  std::string line;
  std::uint64_t nextId = 1;
  std::uint64_t interruptId = 0;
  std::uint32_t timeUs = 0;
  for (int number = 1; std::getline(lines, line); ++number) {
    line = line.substr(0, line.find('#'));
    LineReader reader{std::istringstream(line)};
    std::string kind;
    if (!(reader.words >> kind)) continue;
    const auto bad = [&] {
      return fail(ErrorCode::InvalidInput, "trace line " + std::to_string(number) + ": cannot read \"" + line + "\"");
    };
    timeUs += 1000;
    if (kind == "control") {
      unsigned long type = 0, request = 0, value = 0, index = 0, length = 0;
      Packet submit;
      submit.id = nextId++;
      submit.transferType = kTypeControl;
      if (!reader.hex(type, 0xFF) || !reader.hex(request, 0xFF) || !reader.hex(value, 0xFFFF) ||
          !reader.hex(index, 0xFFFF) || !reader.hex(length, 0xFFFF) || !reader.arrow())
        return bad();
      submit.endpoint = static_cast<std::uint8_t>(type & 0x80);
      submit.hasSetup = true;
      submit.setup = {static_cast<std::uint8_t>(type),         static_cast<std::uint8_t>(request),
                      static_cast<std::uint8_t>(value & 0xFF),  static_cast<std::uint8_t>(value >> 8),
                      static_cast<std::uint8_t>(index & 0xFF),  static_cast<std::uint8_t>(index >> 8),
                      static_cast<std::uint8_t>(length & 0xFF), static_cast<std::uint8_t>(length >> 8)};
      submit.urbLength = static_cast<std::uint32_t>(length);
      Packet complete;
      complete.id = submit.id;
      complete.event = 'C';
      complete.transferType = kTypeControl;
      complete.endpoint = submit.endpoint;
      if (!reader.outcome(complete.status, complete.data)) return bad();
      complete.urbLength = static_cast<std::uint32_t>(complete.data.size());
      writePacket(out, submit, busNumber, deviceNumber, timeUs);
      writePacket(out, complete, busNumber, deviceNumber, timeUs + 500);
    } else if (kind == "interrupt-in") {
      unsigned long endpoint = 0;
      if (!reader.hex(endpoint, 0xFF)) return bad();
      std::string next;
      std::streampos at = reader.words.tellg();
      if (!(reader.words >> next)) return bad();
      if (next == "->") {
        Packet complete;
        complete.id = interruptId;
        complete.event = 'C';
        complete.transferType = kTypeInterrupt;
        complete.endpoint = static_cast<std::uint8_t>(endpoint);
        if (interruptId == 0 || !reader.outcome(complete.status, complete.data)) return bad();
        complete.urbLength = static_cast<std::uint32_t>(complete.data.size());
        writePacket(out, complete, busNumber, deviceNumber, timeUs);
        interruptId = 0;
      } else {
        reader.words.seekg(at);
        unsigned long length = 0;
        std::string submitted;
        if (!reader.hex(length, 0xFFFF) || !(reader.words >> submitted) || submitted != "submitted") return bad();
        Packet submit;
        submit.id = interruptId = nextId++;
        submit.transferType = kTypeInterrupt;
        submit.endpoint = static_cast<std::uint8_t>(endpoint);
        submit.urbLength = static_cast<std::uint32_t>(length);
        writePacket(out, submit, busNumber, deviceNumber, timeUs);
      }
    } else {
      return bad();
    }
  }
  return out;
}

}  // namespace scanstation::emulated
