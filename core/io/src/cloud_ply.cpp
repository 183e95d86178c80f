#include "scanstation/io/cloud_ply.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "scanstation/common/files.hpp"
#include "text_tokens.hpp"

namespace scanstation {
namespace {

using text::isBlank;
using text::nextToken;
using text::parseNumber;
using text::quoteForMessage;

// Records are copied to and from memory as they are; a big-endian host would have to swap them.
static_assert(std::endian::native == std::endian::little, "cloud PLY records are read and written with memcpy");

constexpr std::string_view kCloudTag = "scanstation-cloud";
constexpr std::uint64_t kCloudVersion = 1;
constexpr std::size_t kMaxHeads = 256;  // a head index is a uchar

// ---- text -----------------------------------------------------------------------------------

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && isBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && isBlank(text.back())) text.remove_suffix(1);
  return text;
}

std::string shown(double value) {
  std::array<char, 32> buffer;  // enough for any double in shortest form
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), end);
}

// The lines of a text, without their ends ('\n' or "\r\n"), numbered from `firstNumber`.
class Lines {
 public:
  explicit Lines(std::string_view text, std::size_t firstNumber = 1) : text_(text), number_(firstNumber - 1) {}

  std::optional<std::string_view> next() {
    if (pos_ >= text_.size()) return std::nullopt;
    const std::size_t newline = text_.find('\n', pos_);
    const std::size_t end = newline == std::string_view::npos ? text_.size() : newline;
    std::string_view line = text_.substr(pos_, end - pos_);
    start_ = pos_;
    pos_ = newline == std::string_view::npos ? text_.size() : newline + 1;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  std::size_t number() const { return number_; }    // of the line next() returned last
  std::size_t lineStart() const { return start_; }  // where that line begins
  std::size_t offset() const { return pos_; }       // where the rest begins
  std::size_t remaining() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t start_ = 0;
  std::size_t number_;
};

// ---- scalar types -----------------------------------------------------------------------------

enum class Scalar : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Scalar> scalarNamed(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, Scalar>, 16> kNames{{
      {"char", Scalar::Int8},
      {"int8", Scalar::Int8},
      {"uchar", Scalar::UInt8},
      {"uint8", Scalar::UInt8},
      {"short", Scalar::Int16},
      {"int16", Scalar::Int16},
      {"ushort", Scalar::UInt16},
      {"uint16", Scalar::UInt16},
      {"int", Scalar::Int32},
      {"int32", Scalar::Int32},
      {"uint", Scalar::UInt32},
      {"uint32", Scalar::UInt32},
      {"float", Scalar::Float32},
      {"float32", Scalar::Float32},
      {"double", Scalar::Float64},
      {"float64", Scalar::Float64},
  }};
  const auto it = std::ranges::find(kNames, name, &std::pair<std::string_view, Scalar>::first);
  if (it == kNames.end()) return std::nullopt;
  return it->second;
}

std::size_t sizeOf(Scalar type) {
  switch (type) {
    case Scalar::Int8:
    case Scalar::UInt8:
      return 1;
    case Scalar::Int16:
    case Scalar::UInt16:
      return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32:
      return 4;
    case Scalar::Float64:
      return 8;
  }
  return 0;
}

bool isInteger(Scalar type) { return type != Scalar::Float32 && type != Scalar::Float64; }

template <typename T>
double loadAs(const char* bytes) {
  T value;
  std::memcpy(&value, bytes, sizeof value);
  return static_cast<double>(value);
}

// One little-endian binary value, exactly as a double.
double loadScalar(const char* bytes, Scalar type) {
  switch (type) {
    case Scalar::Int8:
      return loadAs<std::int8_t>(bytes);
    case Scalar::UInt8:
      return loadAs<std::uint8_t>(bytes);
    case Scalar::Int16:
      return loadAs<std::int16_t>(bytes);
    case Scalar::UInt16:
      return loadAs<std::uint16_t>(bytes);
    case Scalar::Int32:
      return loadAs<std::int32_t>(bytes);
    case Scalar::UInt32:
      return loadAs<std::uint32_t>(bytes);
    case Scalar::Float32:
      return loadAs<float>(bytes);
    case Scalar::Float64:
      return loadAs<double>(bytes);
  }
  return 0;
}

// ---- the header -------------------------------------------------------------------------------

enum class Format { Ascii, BinaryLittleEndian };

struct Property {
  std::string name;
  Scalar type = Scalar::Float32;    // of the value, or of a list's items
  std::optional<Scalar> listCount;  // the type of a list's count; none for a scalar
  std::size_t line = 0;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::size_t line = 0;
  std::vector<Property> properties;
};

bool hasLists(const Element& element) {
  return std::ranges::any_of(element.properties, [](const Property& p) { return p.listCount.has_value(); });
}

// The fields of a CloudPoint, in the order of the product's records.
enum FieldIndex : std::size_t { kX, kY, kZ, kNx, kNy, kNz, kConfidence, kHead, kFieldCount };
constexpr std::array<std::string_view, kFieldCount> kFieldNames{"x", "y", "z", "nx", "ny", "nz", "confidence", "head"};
using FieldValues = std::array<double, kFieldCount>;
constexpr FieldValues kFieldDefaults{0, 0, 0, 0, 0, 0, 1, 0};

// Where a field of the point is found in a vertex record.
struct FieldSource {
  std::size_t property = 0;  // index among the vertex element's properties
  std::size_t offset = 0;    // byte offset in a binary record
  Scalar type = Scalar::Float32;
};

struct VertexLayout {
  std::array<std::optional<FieldSource>, kFieldCount> fields;
  std::size_t recordSize = 0;  // bytes of a binary record
};

// ---- the product's record -----------------------------------------------------------------------

// x y z nx ny nz confidence as little-endian floats, then head as a uchar: 29 bytes, unaligned.
constexpr std::size_t kRecordBytes = kHead * sizeof(float) + 1;

void storeRecord(char* out, const CloudPoint& point) {
  std::memcpy(out, point.position.data(), 3 * sizeof(float));
  std::memcpy(out + 3 * sizeof(float), point.normal.data(), 3 * sizeof(float));
  std::memcpy(out + 6 * sizeof(float), &point.confidence, sizeof(float));
  out[kHead * sizeof(float)] = static_cast<char>(point.head);
}

CloudPoint loadRecord(const char* record) {
  CloudPoint point;
  std::memcpy(point.position.data(), record, 3 * sizeof(float));
  std::memcpy(point.normal.data(), record + 3 * sizeof(float), 3 * sizeof(float));
  std::memcpy(&point.confidence, record + 6 * sizeof(float), sizeof(float));
  point.head = static_cast<std::uint8_t>(record[kHead * sizeof(float)]);
  return point;
}

// Whether a binary vertex record is the product's record, which loads with plain copies.
bool isProductRecord(const VertexLayout& layout) {
  for (std::size_t k = 0; k < kFieldCount; ++k) {
    const auto& field = layout.fields[k];
    const Scalar type = k == kHead ? Scalar::UInt8 : Scalar::Float32;
    if (!field || field->type != type || field->offset != k * sizeof(float)) return false;
  }
  return layout.recordSize == kRecordBytes;
}

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::size_t vertex = 0;  // index of the vertex element
  VertexLayout layout;
  std::vector<std::string> heads;  // from the head comments
  bool isCloud = false;            // has the scanstation-cloud comment
};

Error errorAtLine(std::string_view source, std::size_t line, ErrorCode code, const std::string& what) {
  return Error{code, std::string(source) + ":" + std::to_string(line) + ": " + what};
}

Error fileError(std::string_view source, ErrorCode code, const std::string& what) {
  return Error{code, std::string(source) + ": " + what};
}

// Where the header ends: the lines before the end_header line, their count, and the offset of
// the data after it.
struct HeaderExtent {
  std::string_view text;
  std::size_t endLine = 0;
  std::size_t dataOffset = 0;
};

Result<HeaderExtent> locateHeader(std::string_view bytes, std::string_view source) {
  Lines lines(bytes);
  const auto magic = lines.next();
  if (!magic) return fail(fileError(source, ErrorCode::InvalidInput, "not a PLY file: it is empty"));
  if (trimmed(*magic) != "ply")
    return fail(
        fileError(source, ErrorCode::InvalidInput, "not a PLY file: it starts with " + quoteForMessage(*magic) + ", not 'ply'"));
  while (const auto line = lines.next()) {
    if (trimmed(*line) == "end_header")
      return HeaderExtent{bytes.substr(0, lines.lineStart()), lines.number(), lines.offset()};
  }
  return fail(fileError(source, ErrorCode::InvalidInput, "missing end_header: the header never ends"));
}

// Which CloudPoint fields the vertex element holds, and where.
Result<VertexLayout> vertexLayout(const Element& vertex, std::string_view source) {
  VertexLayout layout;
  for (std::size_t i = 0; i < vertex.properties.size(); ++i) {
    const Property& p = vertex.properties[i];
    if (p.listCount)
      return fail(errorAtLine(source, p.line, ErrorCode::InvalidInput,
                              "vertex property " + quoteForMessage(p.name) + " is a list; vertices take only scalar properties"));
    const auto field = std::ranges::find(kFieldNames, p.name);
    if (field != kFieldNames.end()) {
      auto& slot = layout.fields[static_cast<std::size_t>(field - kFieldNames.begin())];
      if (slot)
        return fail(errorAtLine(source, p.line, ErrorCode::InvalidInput, "second vertex property " + quoteForMessage(p.name)));
      slot = FieldSource{i, layout.recordSize, p.type};
    }
    layout.recordSize += sizeOf(p.type);
  }
  for (const std::size_t axis : {kX, kY, kZ}) {
    if (!layout.fields[axis])
      return fail(errorAtLine(source, vertex.line, ErrorCode::InvalidInput,
                              "the vertex element has no property " + quoteForMessage(kFieldNames[axis])));
  }
  return layout;
}

class HeaderParser {
 public:
  // `dataBytes`: how many bytes follow the header, for the sanity check of the counts.
  HeaderParser(std::string_view source, std::size_t dataBytes) : source_(source), dataBytes_(dataBytes) {}

  Status parseLine(std::string_view line, std::size_t number) {
    line_ = number;
    std::string_view rest = line;
    const std::string_view keyword = nextToken(rest);
    if (keyword == "format") return parseFormat(rest);
    if (keyword == "comment") return parseComment(rest);
    if (keyword == "element") return parseElement(rest);
    if (keyword == "property") return parseProperty(rest);
    if (keyword == "obj_info" || keyword.empty()) return {};
    return fail(lineError(ErrorCode::InvalidInput, "unknown header line " + quoteForMessage(trimmed(line))));
  }

  Result<Header> finish() && {
    if (!formatSeen_) return fail(fileError(source_, ErrorCode::InvalidInput, "the header has no format line"));
    const auto vertex = std::ranges::find(header_.elements, "vertex", &Element::name);
    if (vertex == header_.elements.end())
      return fail(fileError(source_, ErrorCode::InvalidInput, "the header declares no vertex element"));
    for (const Element& element : header_.elements) {
      if (auto fits = checkCount(element); !fits) return fail(fits.error());
    }
    auto layout = vertexLayout(*vertex, source_);
    if (!layout) return fail(layout.error());
    header_.vertex = static_cast<std::size_t>(vertex - header_.elements.begin());
    header_.layout = *layout;
    return std::move(header_);
  }

 private:
  Error lineError(ErrorCode code, const std::string& what) const { return errorAtLine(source_, line_, code, what); }

  Status parseFormat(std::string_view rest) {
    const std::string_view name = nextToken(rest);
    const std::string_view version = nextToken(rest);
    if (formatSeen_) return fail(lineError(ErrorCode::InvalidInput, "second format line"));
    if (version.empty() || !nextToken(rest).empty())
      return fail(lineError(ErrorCode::InvalidInput, "malformed format line, expected 'format TYPE 1.0'"));
    if (name == "binary_big_endian")
      return fail(lineError(ErrorCode::Unsupported,
                            "format binary_big_endian is not supported (only ascii and binary_little_endian)"));
    if (name != "ascii" && name != "binary_little_endian")
      return fail(lineError(ErrorCode::InvalidInput, "unknown format " + quoteForMessage(name)));
    if (version != "1.0")
      return fail(lineError(ErrorCode::Unsupported, "PLY version " + quoteForMessage(version) + " is not supported (only 1.0)"));
    header_.format = name == "ascii" ? Format::Ascii : Format::BinaryLittleEndian;
    formatSeen_ = true;
    return {};
  }

  Status parseComment(std::string_view rest) {
    const std::string_view topic = nextToken(rest);
    if (topic == "head") return parseHeadComment(rest);
    if (topic == kCloudTag) return parseCloudComment(rest);
    return {};  // any other comment is free text
  }

  // `comment head INDEX ID`, the indices counting up from 0.
  Status parseHeadComment(std::string_view rest) {
    const std::string_view indexToken = nextToken(rest);
    const std::string_view id = nextToken(rest);
    const auto index = parseNumber<std::uint64_t>(indexToken);
    if (!index || id.empty() || !nextToken(rest).empty())
      return fail(lineError(ErrorCode::InvalidInput, "malformed head comment, expected 'comment head INDEX ID'"));
    auto& heads = header_.heads;
    if (*index != heads.size())
      return fail(lineError(ErrorCode::InvalidInput, "comment for head " + std::string(indexToken) +
                                                         ", expected head " + std::to_string(heads.size()) +
                                                         " (head comments count up from 0)"));
    if (heads.size() == kMaxHeads)
      return fail(lineError(ErrorCode::InvalidInput, "more than " + std::to_string(kMaxHeads) + " head comments"));
    heads.emplace_back(id);
    return {};
  }

  // `comment scanstation-cloud version K`.
  Status parseCloudComment(std::string_view rest) {
    const std::string_view word = nextToken(rest);
    const std::string_view versionToken = nextToken(rest);
    const auto version = parseNumber<std::uint64_t>(versionToken);
    if (word != "version" || !version || !nextToken(rest).empty())
      return fail(lineError(ErrorCode::InvalidInput,
                            "malformed scanstation-cloud comment, expected 'comment scanstation-cloud version 1'"));
    if (*version != kCloudVersion)
      return fail(lineError(ErrorCode::Unsupported, "scanstation-cloud version " + std::string(versionToken) +
                                                        " is not supported (this build reads version " +
                                                        std::to_string(kCloudVersion) + ")"));
    header_.isCloud = true;
    return {};
  }

  // `element NAME COUNT`.
  Status parseElement(std::string_view rest) {
    const std::string_view name = nextToken(rest);
    const std::string_view countToken = nextToken(rest);
    if (countToken.empty() || !nextToken(rest).empty())
      return fail(lineError(ErrorCode::InvalidInput, "malformed element line, expected 'element NAME COUNT'"));
    const auto count = parseNumber<std::uint64_t>(countToken);
    if (!count)
      return fail(lineError(ErrorCode::InvalidInput, "element " + quoteForMessage(name) + " count " + quoteForMessage(countToken) +
                                                         " is not a count (a non-negative 64-bit integer)"));
    if (name == "vertex" && std::ranges::find(header_.elements, "vertex", &Element::name) != header_.elements.end())
      return fail(lineError(ErrorCode::InvalidInput, "second vertex element"));
    header_.elements.push_back(Element{std::string(name), *count, line_, {}});
    return {};
  }

  // `property TYPE NAME` or `property list COUNT_TYPE ITEM_TYPE NAME`.
  Status parseProperty(std::string_view rest) {
    if (header_.elements.empty())
      return fail(lineError(ErrorCode::InvalidInput, "property line before any element line"));
    Property property;
    property.line = line_;
    std::string_view typeToken = nextToken(rest);
    if (typeToken == "list") {
      const auto countType = typeNamed(nextToken(rest));
      if (!countType) return fail(countType.error());
      if (!isInteger(*countType))
        return fail(lineError(ErrorCode::InvalidInput, "a list count must be of an integer type"));
      property.listCount = *countType;
      typeToken = nextToken(rest);
    }
    const auto type = typeNamed(typeToken);
    if (!type) return fail(type.error());
    property.type = *type;
    property.name = nextToken(rest);
    if (property.name.empty() || !nextToken(rest).empty())
      return fail(lineError(ErrorCode::InvalidInput,
                            "malformed property line, expected 'property TYPE NAME' or "
                            "'property list COUNT_TYPE ITEM_TYPE NAME'"));
    header_.elements.back().properties.push_back(std::move(property));
    return {};
  }

  Result<Scalar> typeNamed(std::string_view token) const {
    if (const auto type = scalarNamed(token)) return *type;
    if (token.empty()) return fail(lineError(ErrorCode::InvalidInput, "property line without a type"));
    return fail(lineError(ErrorCode::InvalidInput, "unknown property type " + quoteForMessage(token)));
  }

  // Every record takes at least one byte, so a count beyond the size of the data is a lie that
  // must not reach an allocation.
  Status checkCount(const Element& element) const {
    if (element.properties.empty() || element.count <= dataBytes_) return {};
    return fail(errorAtLine(source_, element.line, ErrorCode::Corrupt,
                            "element " + quoteForMessage(element.name) + " declares " + std::to_string(element.count) +
                                " records, more than the " + std::to_string(dataBytes_) +
                                " bytes after the header can hold"));
  }

  std::string_view source_;
  std::size_t dataBytes_;
  std::size_t line_ = 0;
  bool formatSeen_ = false;
  Header header_;
};

Result<Header> parseHeader(const HeaderExtent& extent, std::size_t dataBytes, std::string_view source) {
  HeaderParser parser(source, dataBytes);
  Lines lines(extent.text);
  lines.next();  // the magic, checked by locateHeader
  while (const auto line = lines.next()) {
    if (auto parsed = parser.parseLine(*line, lines.number()); !parsed) return fail(parsed.error());
  }
  return std::move(parser).finish();
}

// ---- the data ---------------------------------------------------------------------------------

std::string recordName(const Element& element, std::uint64_t index) {
  return element.name + " " + std::to_string(index);
}

Error truncated(std::string_view source, const Element& element, std::uint64_t index) {
  return fileError(source, ErrorCode::Corrupt,
                   "truncated: " + recordName(element, index) + " of " + std::to_string(element.count));
}

// The point of one vertex's field values, or why they make none.
Result<CloudPoint> makePoint(const FieldValues& values, std::size_t headCount) {
  std::array<float, kHead> floats;
  for (std::size_t k = 0; k < kHead; ++k) {
    if (!(std::abs(values[k]) <= std::numeric_limits<float>::max()))  // also false for NaN
      return fail(ErrorCode::InvalidInput,
                  std::string(kFieldNames[k]) + " " + shown(values[k]) + " is not a finite float");
    floats[k] = static_cast<float>(values[k]);
  }
  const double head = values[kHead];
  if (!(head >= 0 && head < static_cast<double>(headCount) && head == std::floor(head)))
    return fail(ErrorCode::InvalidInput,
                "head " + shown(head) + " is out of range: the file names " + std::to_string(headCount) + " head(s)");
  CloudPoint point;
  point.position = {floats[kX], floats[kY], floats[kZ]};
  point.normal = {floats[kNx], floats[kNy], floats[kNz]};
  point.confidence = floats[kConfidence];
  point.head = static_cast<std::uint8_t>(head);
  return point;
}

// makePoint's checks, for a point loaded as it is.
bool isReadable(const CloudPoint& point, std::size_t headCount) {
  return point.position.allFinite() && point.normal.allFinite() && std::isfinite(point.confidence) &&
         point.head < headCount;
}

// The field values of one vertex: `value(source)` for the fields it has, the defaults for the others.
template <typename Value>
FieldValues fieldValues(const VertexLayout& layout, Value value) {
  FieldValues values = kFieldDefaults;
  for (std::size_t k = 0; k < kFieldCount; ++k) {
    if (const auto& field = layout.fields[k]) values[k] = value(*field);
  }
  return values;
}

class BinaryData {
 public:
  BinaryData(std::string_view data, std::string_view source) : data_(data), source_(source) {}

  Status skip(const Element& element) {
    if (!hasLists(element)) {
      if (auto records = takeRecords(element, fixedSize(element)); !records) return fail(records.error());
      return {};
    }
    for (std::uint64_t i = 0; i < element.count; ++i) {
      if (auto skipped = skipRecord(element, i); !skipped) return skipped;
    }
    return {};
  }

  Status readVertices(const Element& vertex, const VertexLayout& layout, std::size_t headCount,
                      std::vector<CloudPoint>& points) {
    const auto records = takeRecords(vertex, layout.recordSize);
    if (!records) return fail(records.error());
    points.reserve(vertex.count);  // the records are all there
    const bool productRecords = isProductRecord(layout);
    for (std::uint64_t i = 0; i < vertex.count; ++i) {
      const char* record = *records + i * layout.recordSize;
      if (productRecords) {
        // The common case, copied as it is; a point that fails the checks takes the general path,
        // which says why.
        if (const CloudPoint point = loadRecord(record); isReadable(point, headCount)) {
          points.push_back(point);
          continue;
        }
      }
      const auto load = [record](const FieldSource& field) { return loadScalar(record + field.offset, field.type); };
      auto point = makePoint(fieldValues(layout, load), headCount);
      if (!point) return fail(point.error().context(std::string(source_) + ": " + recordName(vertex, i)));
      points.push_back(*point);
    }
    return {};
  }

  Status finish() const {
    if (pos_ == data_.size()) return {};
    return fail(fileError(source_, ErrorCode::Corrupt,
                          std::to_string(data_.size() - pos_) + " byte(s) after the last element"));
  }

 private:
  std::size_t remaining() const { return data_.size() - pos_; }

  static std::size_t fixedSize(const Element& element) {
    std::size_t size = 0;
    for (const Property& p : element.properties) size += sizeOf(p.type);
    return size;
  }

  // The start of the element's records of `size` bytes each, all of which must be there.
  Result<const char*> takeRecords(const Element& element, std::size_t size) {
    const char* start = data_.data() + pos_;
    if (size == 0) return start;
    const std::uint64_t available = remaining() / size;
    if (element.count > available) return fail(truncated(source_, element, available));
    pos_ += element.count * size;
    return start;
  }

  bool advance(std::uint64_t bytes) {
    if (bytes > remaining()) return false;
    pos_ += bytes;
    return true;
  }

  // One record of an element with list properties.
  Status skipRecord(const Element& element, std::uint64_t index) {
    for (const Property& p : element.properties) {
      std::uint64_t bytes = sizeOf(p.type);
      if (p.listCount) {
        const char* countBytes = data_.data() + pos_;
        if (!advance(sizeOf(*p.listCount))) return fail(truncated(source_, element, index));
        const double count = loadScalar(countBytes, *p.listCount);
        if (count < 0)
          return fail(fileError(
              source_, ErrorCode::Corrupt,
              recordName(element, index) + ": list " + quoteForMessage(p.name) + " has a negative count " + shown(count)));
        bytes *= static_cast<std::uint64_t>(count);  // at most 2^32 items of 8 bytes
      }
      if (!advance(bytes)) return fail(truncated(source_, element, index));
    }
    return {};
  }

  std::string_view data_;
  std::string_view source_;
  std::size_t pos_ = 0;
};

// Ascii data: one record per line, blank lines ignored.
class AsciiData {
 public:
  AsciiData(std::string_view data, std::size_t firstLine, std::string_view source)
      : lines_(data, firstLine), source_(source) {}

  Status skip(const Element& element) {
    if (element.properties.empty()) return {};  // such records take no line
    for (std::uint64_t i = 0; i < element.count; ++i) {
      if (auto read = readRecord(element, i); !read) return read;
    }
    return {};
  }

  Status readVertices(const Element& vertex, const VertexLayout& layout, std::size_t headCount,
                      std::vector<CloudPoint>& points) {
    // Every value takes at least two characters (one with its separator): reserve no more than fits.
    points.reserve(std::min<std::uint64_t>(vertex.count, lines_.remaining() / (2 * vertex.properties.size()) + 1));
    for (std::uint64_t i = 0; i < vertex.count; ++i) {
      if (auto read = readRecord(vertex, i); !read) return read;
      const auto parsed = [this](const FieldSource& field) { return values_[field.property]; };
      auto point = makePoint(fieldValues(layout, parsed), headCount);
      if (!point) return fail(point.error().context(where(vertex, i)));
      points.push_back(*point);
    }
    return {};
  }

  Status finish() {
    const auto row = nextRow();
    if (!row) return {};
    return fail(errorAtLine(source_, lines_.number(), ErrorCode::Corrupt,
                            "data after the last element: " + quoteForMessage(trimmed(*row))));
  }

 private:
  std::string where(const Element& element, std::uint64_t index) const {
    return std::string(source_) + ":" + std::to_string(lines_.number()) + ": " + recordName(element, index);
  }

  Error rowError(const Element& element, std::uint64_t index, const std::string& what) const {
    return Error{ErrorCode::InvalidInput, where(element, index) + ": " + what};
  }

  std::optional<std::string_view> nextRow() {
    while (const auto line = lines_.next()) {
      if (!trimmed(*line).empty()) return line;
    }
    return std::nullopt;
  }

  // Reads the next row as record `index` of `element`: its scalar values into values_ (list
  // items are checked and dropped).
  Status readRecord(const Element& element, std::uint64_t index) {
    auto row = nextRow();
    if (!row) return fail(truncated(source_, element, index));
    values_.clear();
    for (const Property& p : element.properties) {
      const auto value = nextValue(*row, element, index, p);
      if (!value) return fail(value.error());
      if (!p.listCount) {
        values_.push_back(*value);
        continue;
      }
      // A row of n characters holds fewer than n values.
      if (!(*value >= 0 && *value == std::floor(*value) && *value <= static_cast<double>(row->size())))
        return fail(rowError(
            element, index,
            "list " + quoteForMessage(p.name) + " count " + shown(*value) + " is not a count of the values that follow"));
      for (auto item = static_cast<std::uint64_t>(*value); item > 0; --item) {
        if (auto itemValue = nextValue(*row, element, index, p); !itemValue) return fail(itemValue.error());
      }
    }
    if (const auto extra = nextToken(*row); !extra.empty())
      return fail(rowError(element, index,
                           "more values than the header declares: " + quoteForMessage(extra) + " after property " +
                               quoteForMessage(element.properties.back().name)));
    return {};
  }

  Result<double> nextValue(std::string_view& row, const Element& element, std::uint64_t index,
                           const Property& property) const {
    const std::string_view token = nextToken(row);
    if (token.empty()) return fail(rowError(element, index, "the row ends before property " + quoteForMessage(property.name)));
    const auto value = parseNumber<double>(token);
    if (value) return *value;
    const char* why = value.error() == std::errc::result_out_of_range ? " is out of range" : " is not a number";
    return fail(rowError(element, index, quoteForMessage(token) + why + " (property " + quoteForMessage(property.name) + ")"));
  }

  Lines lines_;
  std::string_view source_;
  std::vector<double> values_;  // scratch space reused by every row
};

template <typename Data>
Result<PointCloud> readData(Data& data, const Header& header) {
  PointCloud cloud;
  cloud.heads = header.heads;
  if (cloud.heads.empty() && !header.isCloud) cloud.heads.emplace_back("unknown");
  for (std::size_t i = 0; i < header.elements.size(); ++i) {
    const Element& element = header.elements[i];
    const Status read = i == header.vertex ? data.readVertices(element, header.layout, cloud.heads.size(), cloud.points)
                                           : data.skip(element);
    if (!read) return fail(read.error());
  }
  if (auto end = data.finish(); !end) return fail(end.error());
  return cloud;
}

// ---- the writer -------------------------------------------------------------------------------

bool isPlainId(std::string_view id) {
  return !id.empty() && std::ranges::none_of(id, [](char c) {
    const auto byte = static_cast<unsigned char>(c);
    return byte <= 0x20 || byte == 0x7f;
  });
}

std::optional<std::string_view> nonFiniteField(const CloudPoint& point) {
  if (!point.position.allFinite()) return "position";
  if (!point.normal.allFinite()) return "normal";
  if (!std::isfinite(point.confidence)) return "confidence";
  return std::nullopt;
}

// What writeCloudPly refuses: what readCloudPly would not load back as it is.
Status checkWritable(const PointCloud& cloud) {
  const auto refuse = [](const std::string& why) { return fail(ErrorCode::InvalidInput, why); };
  if (cloud.heads.size() > kMaxHeads)
    return refuse(std::to_string(cloud.heads.size()) + " heads, more than the " + std::to_string(kMaxHeads) +
                  " a uchar head index can tell apart");
  for (std::size_t i = 0; i < cloud.heads.size(); ++i) {
    if (!isPlainId(cloud.heads[i]))
      return refuse("head " + std::to_string(i) + " id " + quoteForMessage(cloud.heads[i]) +
                    " is empty or holds white space or control characters");
  }
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const CloudPoint& point = cloud.points[i];
    if (point.head >= cloud.heads.size())
      return refuse("point " + std::to_string(i) + " has head " + std::to_string(point.head) + ", but the cloud has " +
                    std::to_string(cloud.heads.size()) + " head(s)");
    if (const auto field = nonFiniteField(point))
      return refuse("point " + std::to_string(i) + " has a non-finite " + std::string(*field));
  }
  return {};
}

std::string formatHeader(const PointCloud& cloud) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment " + std::string(kCloudTag) + " version " +
                    std::to_string(kCloudVersion) + "\n";
  for (std::size_t i = 0; i < cloud.heads.size(); ++i)
    out += "comment head " + std::to_string(i) + " " + cloud.heads[i] + "\n";
  out += "element vertex " + std::to_string(cloud.points.size()) + "\n";
  for (std::size_t k = 0; k < kHead; ++k) out += "property float " + std::string(kFieldNames[k]) + "\n";
  out += "property uchar head\nend_header\n";
  return out;
}

std::string formatCloud(const PointCloud& cloud) {
  std::string out = formatHeader(cloud);
  const std::size_t headerSize = out.size();
  // Not resize_and_overwrite: libstdc++ 12 hands its operation a wrong size when it must grow.
  out.resize(headerSize + kRecordBytes * cloud.points.size());
  char* record = out.data() + headerSize;
  for (const CloudPoint& point : cloud.points) {
    storeRecord(record, point);
    record += kRecordBytes;
  }
  return out;
}

}  // namespace

Result<PointCloud> parseCloudPly(std::string_view bytes, std::string_view source) {
  const auto extent = locateHeader(bytes, source);
  if (!extent) return fail(extent.error());
  const std::string_view data = bytes.substr(extent->dataOffset);
  const auto header = parseHeader(*extent, data.size(), source);
  if (!header) return fail(header.error());
  if (header->format == Format::Ascii) {
    AsciiData ascii(data, extent->endLine + 1, source);
    return readData(ascii, *header);
  }
  BinaryData binary(data, source);
  return readData(binary, *header);
}

Result<PointCloud> readCloudPly(const std::filesystem::path& path) {
  const auto bytes = readFile(path);
  if (!bytes) return fail(bytes.error());
  return parseCloudPly(*bytes, path.string());
}

Status writeCloudPly(const std::filesystem::path& path, const PointCloud& cloud) {
  if (auto writable = checkWritable(cloud); !writable)
    return fail(writable.error().context(path.string() + ": cannot write cloud PLY"));
  return writeFileAtomically(path, std::string_view(formatCloud(cloud)));
}

}  // namespace scanstation
