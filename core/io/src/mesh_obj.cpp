#include "scanstation/io/mesh_obj.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <expected>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "scanstation/common/files.hpp"
#include "text_tokens.hpp"

namespace scanstation {
namespace {

using text::isBlank;
using text::nextToken;
using text::parseNumber;
using text::quoteForMessage;

// ---- tokens and numbers -------------------------------------------------------------------

// The vertex index of one face corner, "i", "i/j", "i/j/k" or "i//k"; the texture and normal
// indices must be integers but are not used. std::errc::invalid_argument when the corner is
// malformed, result_out_of_range when its vertex index does not fit 64 bits.
std::expected<std::int64_t, std::errc> cornerVertexIndex(std::string_view corner) {
  const auto malformed = std::unexpected(std::errc::invalid_argument);
  std::array<std::string_view, 3> parts{};
  std::size_t count = 0;
  for (;;) {
    if (count == parts.size()) return malformed;  // more than two slashes
    const std::size_t slash = corner.find('/');
    parts[count++] = corner.substr(0, slash);
    if (slash == std::string_view::npos) break;
    corner.remove_prefix(slash + 1);
  }
  const auto isInteger = [](std::string_view part) { return parseNumber<std::int64_t>(part).has_value(); };
  // Only the texture index of "i//k" may be empty.
  const bool emptyTextureAllowed = count == 3;
  if (count >= 2 && !(parts[1].empty() && emptyTextureAllowed) && !isInteger(parts[1])) return malformed;
  if (count == 3 && !isInteger(parts[2])) return malformed;
  return parseNumber<std::int64_t>(parts[0]);
}

bool isIgnoredStatement(std::string_view keyword) {
  static constexpr std::array<std::string_view, 9> kIgnored = {"vn", "vt", "vp", "o", "g", "s", "usemtl", "mtllib", "l"};
  return std::ranges::find(kIgnored, keyword) != kIgnored.end();
}

// ---- the parser -----------------------------------------------------------------------------

class ObjParser {
 public:
  explicit ObjParser(std::string_view source) : source_(source) {}

  Status parseLine(std::string_view line) {
    ++lineNumber_;
    line = line.substr(0, line.find('#'));  // a comment runs to the end of the line
    const std::string_view keyword = nextToken(line);
    if (keyword.empty()) return {};
    if (keyword == "v") return parseVertex(line);
    if (keyword == "f") return parseFace(line);
    if (isIgnoredStatement(keyword)) return {};
    return fail(lineError("unknown statement " + quoteForMessage(keyword)));
  }

  Result<TriangleMesh> finish() && {
    if (mesh_.triangles.empty())
      return fail(ErrorCode::InvalidInput, std::string(source_) + ": no triangles (" +
                                               std::to_string(mesh_.vertices.size()) + " vertices, no faces)");
    return std::move(mesh_);
  }

 private:
  Error lineError(const std::string& what) const {
    return Error{ErrorCode::InvalidInput, std::string(source_) + ":" + std::to_string(lineNumber_) + ": " + what};
  }

  // `v x y z [w | r g b ...]`: every value a finite number, the first three the position.
  Status parseVertex(std::string_view rest) {
    Eigen::Vector3f position;
    int count = 0;
    for (std::string_view token = nextToken(rest); !token.empty(); token = nextToken(rest)) {
      const auto value = parseNumber<float>(token);
      const auto bad = [&](std::string_view why) {
        return fail(lineError("vertex value " + std::to_string(count + 1) + " " + quoteForMessage(token) + " " + std::string(why)));
      };
      if (!value && value.error() == std::errc::result_out_of_range) return bad("is out of range for a float");
      if (!value) return bad("is not a number");
      if (!std::isfinite(*value)) return bad("is not finite");
      if (count < 3) position[count] = *value;
      ++count;
    }
    if (count < 3)
      return fail(lineError("vertex has " + std::to_string(count) + " coordinate(s), needs x y z"));
    if (mesh_.vertices.size() == std::numeric_limits<std::uint32_t>::max())
      return fail(lineError("too many vertices for 32-bit indices"));
    mesh_.vertices.push_back(position);
    return {};
  }

  // `f c1 c2 c3 [c4 ...]`: a polygon, fan-triangulated from its first corner.
  Status parseFace(std::string_view rest) {
    corners_.clear();
    for (std::string_view token = nextToken(rest); !token.empty(); token = nextToken(rest)) {
      const auto index = resolveCorner(token);
      if (!index) return fail(index.error());
      corners_.push_back(*index);
    }
    if (corners_.size() < 3)
      return fail(lineError("face has " + std::to_string(corners_.size()) + " vertex(es), needs at least 3"));
    if (const auto repeated = repeatedVertex(); repeated)
      return fail(lineError("face repeats vertex " + std::to_string(*repeated + 1)));
    for (std::size_t k = 1; k + 1 < corners_.size(); ++k)
      mesh_.triangles.push_back({corners_[0], corners_[k], corners_[k + 1]});
    return {};
  }

  // A face corner as a 0-based vertex index: positive indices count from the first vertex,
  // negative ones back from the last vertex defined so far.
  Result<std::uint32_t> resolveCorner(std::string_view corner) const {
    const auto index = cornerVertexIndex(corner);
    if (!index && index.error() == std::errc::result_out_of_range) return fail(indexOutOfRange(quoteForMessage(corner)));
    if (!index)
      return fail(lineError("face vertex " + quoteForMessage(corner) + " is not of the form i, i/j, i/j/k or i//k"));
    if (*index == 0) return fail(lineError("vertex index 0 is invalid (OBJ indices start at 1)"));
    const auto count = static_cast<std::int64_t>(mesh_.vertices.size());
    const std::int64_t resolved = *index > 0 ? *index - 1 : count + *index;
    if (resolved < 0 || resolved >= count) return fail(indexOutOfRange(std::to_string(*index)));
    return static_cast<std::uint32_t>(resolved);
  }

  Error indexOutOfRange(const std::string& shown) const {
    return lineError("vertex index " + shown + " is out of range: " + std::to_string(mesh_.vertices.size()) +
                     " vertices are defined above this line");
  }

  // The first vertex the current face uses twice, if any.
  std::optional<std::uint32_t> repeatedVertex() {
    sorted_.assign(corners_.begin(), corners_.end());
    std::ranges::sort(sorted_);
    const auto it = std::ranges::adjacent_find(sorted_);
    if (it == sorted_.end()) return std::nullopt;
    return *it;
  }

  std::string_view source_;
  std::size_t lineNumber_ = 0;
  TriangleMesh mesh_;
  std::vector<std::uint32_t> corners_;  // scratch space reused by every face
  std::vector<std::uint32_t> sorted_;
};

// ---- the writer -----------------------------------------------------------------------------

// What writeObj refuses: anything validate() refuses, and what readObj would not load back.
Status checkWritable(const TriangleMesh& mesh) {
  if (auto valid = mesh.validate(); !valid) return valid;
  if (mesh.triangles.empty()) return fail(ErrorCode::InvalidInput, "mesh has no triangles");
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      return fail(ErrorCode::InvalidInput, "triangle " + std::to_string(i) + " repeats a vertex");
  }
  return {};
}

void appendComment(std::string& out, std::string_view comment) {
  while (!comment.empty()) {
    const std::size_t newline = comment.find('\n');
    std::string_view line = comment.substr(0, newline);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    out.append("# ").append(line).append("\n");
    if (newline == std::string_view::npos) break;
    comment.remove_prefix(newline + 1);
  }
}

std::string formatObj(const TriangleMesh& mesh, std::string_view headerComment) {
  std::string out;
  out.reserve(headerComment.size() + 40 * mesh.vertices.size() + 24 * mesh.triangles.size());
  appendComment(out, headerComment);
  for (const auto& v : mesh.vertices) {
    out += 'v';
    for (int axis = 0; axis < 3; ++axis) {
      out += ' ';
      text::appendNumber(out, v[axis]);
    }
    out += '\n';
  }
  for (const auto& t : mesh.triangles) {
    out += 'f';
    for (const auto index : t) {
      out += ' ';
      text::appendNumber(out, std::uint64_t{index} + 1);
    }
    out += '\n';
  }
  return out;
}

}  // namespace

Result<TriangleMesh> parseObj(std::string_view text, std::string_view source) {
  ObjParser parser(source);
  while (!text.empty()) {
    const std::size_t newline = text.find('\n');
    if (auto parsed = parser.parseLine(text.substr(0, newline)); !parsed) return fail(parsed.error());
    text.remove_prefix(newline == std::string_view::npos ? text.size() : newline + 1);
  }
  return std::move(parser).finish();
}

Result<TriangleMesh> readObj(const std::filesystem::path& path) {
  auto text = readFile(path);
  if (!text) return fail(text.error());
  return parseObj(*text, path.string());
}

Status writeObj(const std::filesystem::path& path, const TriangleMesh& mesh, std::string_view headerComment) {
  if (auto writable = checkWritable(mesh); !writable)
    return fail(writable.error().context(path.string() + ": cannot write OBJ"));
  return writeFileAtomically(path, std::string_view(formatObj(mesh, headerComment)));
}

}  // namespace scanstation
