#include "scanstation/body/body_files.hpp"

#include <fmt/format.h>
#include <bit>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scanstation/common/files.hpp"
#include "scanstation/common/json_fields.hpp"

namespace scanstation::body {

static_assert(std::endian::native == std::endian::little, "body PLY records are read with memcpy");

namespace {

Error bad(std::string_view source, const std::string& what) {
  return {ErrorCode::InvalidInput, fmt::format("{}: {}", source, what)};
}

// The header as labelledMeshToPly writes it, line by line; the counts of its two elements.
Result<std::pair<std::size_t, std::size_t>> readHeader(std::istringstream& in, std::string_view source,
                                                       std::string_view kind) {
  auto expect = [&](std::string_view wanted) -> Status {
    std::string line;
    if (!std::getline(in, line) || line != wanted)
      return fail(bad(source, fmt::format("expected '{}' in the header, found '{}'", wanted, line)));
    return {};
  };
  if (Status s = expect("ply"); !s) return fail(s.error());
  if (Status s = expect("format binary_little_endian 1.0"); !s) return fail(s.error());
  std::string line;
  std::getline(in, line);
  const std::string versioned = fmt::format("comment {} version ", kind);
  if (line.starts_with(versioned) && line != versioned + "1")
    return fail(ErrorCode::Unsupported, fmt::format("{}: {} (this build reads version 1)", source, line.substr(8)));
  if (line != versioned + "1") return fail(bad(source, fmt::format("not a {} file (no '{}1')", kind, versioned)));
  std::size_t vertices = 0, faces = 0;
  while (std::getline(in, line) && line.starts_with("comment ")) {
  }
  if (std::sscanf(line.c_str(), "element vertex %zu", &vertices) != 1)
    return fail(bad(source, fmt::format("expected 'element vertex N', found '{}'", line)));
  for (std::string_view p : {"property float x", "property float y", "property float z"})
    if (Status s = expect(p); !s) return fail(s.error());
  std::getline(in, line);
  if (std::sscanf(line.c_str(), "element face %zu", &faces) != 1)
    return fail(bad(source, fmt::format("expected 'element face N', found '{}'", line)));
  for (std::string_view p : {"property list uchar uint vertex_indices", "property uchar part", "end_header"})
    if (Status s = expect(p); !s) return fail(s.error());
  return std::pair{vertices, faces};
}

Result<float> level(const JsonFields& levels, const std::string& key) {
  auto v = levels.number(key);
  if (!v) return fail(v.error());
  return float(*v);
}

Result<Eigen::Vector3f> vector3(const JsonFields& fields, const std::string& key) {
  auto v = fields.numbers(key, 3);
  if (!v) return fail(v.error());
  return Eigen::Vector3f(float((*v)[0]), float((*v)[1]), float((*v)[2]));
}

Result<BodyPart> partNamed(const JsonFields& fields, const std::string& key) {
  auto name = fields.string(key);
  if (!name) return fail(name.error());
  for (std::size_t p = 0; p < bodyPartCount; ++p)
    if (partName(BodyPart(p)) == *name) return BodyPart(p);
  return fail(ErrorCode::InvalidInput, fmt::format("{}: '{}' is not a body part", fields.pathOf(key), *name));
}

Result<nlohmann::json> readDocument(const std::filesystem::path& path, std::string_view format) {
  auto text = readFile(path);
  if (!text) return fail(text.error());
  const nlohmann::json doc = nlohmann::json::parse(*text, nullptr, false);
  if (doc.is_discarded()) return fail(ErrorCode::InvalidInput, path.string() + ": not valid JSON");
  // Types are checked before values are read: nlohmann's value() throws on a "format" that is
  // not a string or a "version" that is not a number (fuzz/regressions/semantic_json).
  auto fields = JsonFields::of(doc, "");
  auto docFormat = fields ? fields->string("format") : fail(fields.error());
  if (!docFormat || *docFormat != format)
    return fail(ErrorCode::InvalidInput,
                fmt::format("{}: not a {} document (format must be \"{}\")", path.string(), format, format));
  auto version = fields->integer("version", INT64_MIN, INT64_MAX);
  if (!version) return fail(ErrorCode::InvalidInput, path.string() + ": " + version.error().message);
  if (*version != 1)
    return fail(ErrorCode::Unsupported,
                fmt::format("{}: version {} (this build reads version 1)", path.string(), *version));
  return doc;
}

// A number that may be left out (then `otherwise`), but is a number if given.
Result<double> optionalNumber(const JsonFields& fields, const std::string& key, double otherwise) {
  if (!fields.has(key)) return otherwise;
  return fields.number(key);
}

Status readSemanticDocument(const std::filesystem::path& path, StoredBody& body) {
  auto doc = readDocument(path, "scanstation-semantic-body");
  if (!doc) return fail(doc.error());
  auto fields = JsonFields::of(*doc, "");
  auto levels = fields ? fields->object("levels") : fail(fields.error());
  if (!levels) return fail(ErrorCode::InvalidInput, path.string() + ": " + levels.error().message);
  for (auto [key, into] :
       {std::pair{"floor", &body.levels.floor}, std::pair{"crotch", &body.levels.crotch},
        std::pair{"neck", &body.levels.neck}, std::pair{"crown", &body.levels.crown},
        std::pair{"left_armpit", &body.levels.armpit[Left]}, std::pair{"right_armpit", &body.levels.armpit[Right]}}) {
    auto v = level(*levels, key);
    if (!v) return fail(ErrorCode::InvalidInput, path.string() + ": " + v.error().message);
    *into = *v;
  }
  return {};
}

Status readMeasurementsDocument(const std::filesystem::path& path, Measurements& m) {
  auto doc = readDocument(path, "scanstation-measurements");
  if (!doc) return fail(doc.error());
  auto in = [&](const Error& e) { return Error{e.code, path.string() + ": " + e.message}; };
  auto fields = JsonFields::of(*doc, "");
  if (!fields) return fail(in(fields.error()));
  auto stature = fields->object("stature");
  auto statureValue = stature ? stature->number("value") : fail(stature.error());
  if (!statureValue) return fail(in(statureValue.error()));
  m.stature = float(*statureValue);
  auto girths = fields->object("girths");
  if (!girths) return fail(in(girths.error()));
  for (const auto& girth : (*doc)["girths"].items()) {
    const std::string& name = girth.key();
    auto g = girths->object(name);
    if (!g) return fail(in(g.error()));
    auto tape = g->number("value");
    auto plane = tape ? g->object("plane") : fail(tape.error());
    auto point = plane ? vector3(*plane, "point") : fail(plane.error());
    auto normal = point ? vector3(*plane, "normal") : fail(point.error());
    auto part = normal ? partNamed(*g, "part") : fail(normal.error());
    // Optional, but typed: value("contour_length", ...) threw on a string (fuzz/regressions/measurements_json).
    auto contour = part ? optionalNumber(*g, "contour_length", *tape) : fail(part.error());
    auto bridged = contour ? optionalNumber(*g, "bridged_fraction", 0.0) : fail(contour.error());
    if (!bridged) return fail(in(bridged.error()));
    m.girths.push_back({name, float(*tape), float(*contour), *part, *point, normal->normalized(), float(*bridged)});
  }
  auto landmarks = fields->object("landmarks");
  if (!landmarks) return fail(in(landmarks.error()));
  for (const auto& [name, value] : (*doc)["landmarks"].items()) {
    auto p = vector3(*landmarks, name);
    if (!p) return fail(in(p.error()));
    m.landmarks.push_back({name, *p});
  }
  return {};
}

}  // namespace

KeyLevels keyLevelsOf(const Segmentation& s) { return {s.floorY, s.crotchY, s.neckY, s.crownY, s.armpitY}; }

std::string labelledMeshToPly(const TriangleMesh& mesh, const std::vector<BodyPart>& faceParts, std::string_view kind) {
  std::string header = fmt::format("ply\nformat binary_little_endian 1.0\ncomment {} version 1\n", kind);
  for (std::size_t p = 0; p < bodyPartCount; ++p)
    header += fmt::format("comment part {} {}\n", p, partName(BodyPart(p)));
  header += fmt::format("element vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\n",
                        mesh.vertices.size(), mesh.triangles.size()) +
            "property list uchar uint vertex_indices\nproperty uchar part\nend_header\n";
  std::string out = header;
  out.reserve(header.size() + mesh.vertices.size() * 12 + mesh.triangles.size() * 14);
  auto append = [&](const void* data, std::size_t size) { out.append(static_cast<const char*>(data), size); };
  for (const Eigen::Vector3f& v : mesh.vertices) append(v.data(), 12);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const std::uint8_t three = 3, part = std::uint8_t(faceParts[f]);
    append(&three, 1);
    append(mesh.triangles[f].data(), 12);
    append(&part, 1);
  }
  return out;
}

Result<BodySurface> parseLabelledMeshPly(std::string_view bytes, std::string_view source, std::string_view kind) {
  std::istringstream in{std::string(bytes)};
  auto counts = readHeader(in, source, kind);
  if (!counts) return fail(counts.error());
  const auto [vertices, faces] = *counts;
  const std::size_t start = std::size_t(in.tellg());
  // Counts beyond the file's size could not fit: refused before they are multiplied or allocated.
  const std::size_t need =
      vertices > bytes.size() || faces > bytes.size() ? bytes.size() + 1 : vertices * 12 + faces * 14;
  if (bytes.size() < start || bytes.size() - start != need)
    return fail(ErrorCode::Corrupt, fmt::format("{}: {} bytes of data for {} vertices and {} faces", source,
                                                bytes.size() - std::min(bytes.size(), start), vertices, faces));
  BodySurface surface;
  surface.mesh.vertices.resize(vertices);
  const char* data = bytes.data() + start;
  for (Eigen::Vector3f& v : surface.mesh.vertices) {
    float xyz[3];
    std::memcpy(xyz, data, 12);
    v = {xyz[0], xyz[1], xyz[2]};
    data += 12;
  }
  surface.mesh.triangles.resize(faces);
  surface.vertexParts.assign(vertices, BodyPart::Torso);
  std::vector<std::uint8_t> assigned(vertices, 0);
  for (std::size_t f = 0; f < faces; ++f, data += 14) {
    if (std::uint8_t(data[0]) != 3)
      return fail(
          bad(source, fmt::format("face {}: {} corners; a body's faces are triangles", f, int(std::uint8_t(data[0])))));
    std::memcpy(surface.mesh.triangles[f].data(), data + 1, 12);
    const std::uint8_t part = std::uint8_t(data[13]);
    if (part >= bodyPartCount)
      return fail(bad(source, fmt::format("face {}: part {} is not one of the {} parts", f, part, bodyPartCount)));
    surface.faceParts.push_back(BodyPart(part));
    for (std::uint32_t v : surface.mesh.triangles[f]) {
      if (v >= vertices) return fail(bad(source, fmt::format("face {}: vertex {} of {}", f, v, vertices)));
      if (!assigned[v]) surface.vertexParts[v] = BodyPart(part);
      assigned[v] = 1;
    }
  }
  if (Status valid = surface.mesh.validate(); !valid) return fail(bad(source, valid.error().message));
  return surface;
}

Result<StoredBody> readSemanticBody(const std::filesystem::path& dir) {
  StoredBody body;
  auto ply = readFile(dir / "body.ply");
  if (!ply) return fail(ply.error());
  auto surface = parseLabelledMeshPly(*ply, (dir / "body.ply").string(), "scanstation-body");
  if (!surface) return fail(surface.error());
  body.surface = std::move(*surface);
  if (Status s = readSemanticDocument(dir / "semantic.json", body); !s) return fail(s.error());
  if (Status s = readMeasurementsDocument(dir / "measurements.json", body.measurements); !s) return fail(s.error());
  return body;
}

}  // namespace scanstation::body
