#include <fmt/format.h>

#include <toml++/toml.h>

#include "scanstation/body/level_of_detail.hpp"
#include "scanstation/common/files.hpp"

namespace scanstation::body {
namespace {

std::string where(std::string_view source, const toml::node& node) {
  return node.source().begin.line ? fmt::format("{}:{}", source, node.source().begin.line) : std::string(source);
}

Result<float> number(std::string_view source, const toml::node& node, std::string_view key) {
  if (auto v = node.value<double>()) return float(*v);
  return fail(ErrorCode::InvalidInput, fmt::format("{}: {}: expected a number", where(source, node), key));
}

}  // namespace

Result<LevelOfDetail> parseLevelOfDetail(std::string_view text, std::string_view source, const LevelOfDetail& defaults) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return fail(ErrorCode::InvalidInput, fmt::format("{}:{}: {}", source, e.source().begin.line, e.description()));
  }
  LevelOfDetail lod = defaults;
  for (const auto& [key, node] : root) {
    const std::string_view name = key.str();
    if (name == "slice_spacing_mm" || name == "max_deviation_mm") {
      auto v = number(source, node, name);
      if (!v) return fail(v.error());
      (name == "slice_spacing_mm" ? lod.sliceSpacingMm : lod.maxDeviationMm) = *v;
    } else if (name == "parts" && node.is_table()) {
      for (const auto& [partKey, partNode] : *node.as_table()) {
        std::optional<BodyPart> part;
        for (std::size_t p = 0; p < bodyPartCount; ++p)
          if (partName(BodyPart(p)) == partKey.str()) part = BodyPart(p);
        if (!part || !partNode.is_table())
          return fail(ErrorCode::InvalidInput, fmt::format("{}: parts.{}: not a body part (head, chest, torso, left_arm, right_arm, left_leg, right_leg)",
                                                           where(source, partNode), partKey.str()));
        for (const auto& [field, value] : *partNode.as_table()) {
          const std::string path = fmt::format("parts.{}.{}", partKey.str(), field.str());
          if (field.str() != "sector_degrees" && field.str() != "tolerance")
            return fail(ErrorCode::InvalidInput, fmt::format("{}: {}: unknown key (sector_degrees, tolerance)", where(source, value), path));
          auto v = number(source, value, path);
          if (!v) return fail(v.error());
          (field.str() == "sector_degrees" ? lod[*part].sectorDegrees : lod[*part].tolerance) = *v;
        }
      }
    } else {
      return fail(ErrorCode::InvalidInput, fmt::format("{}: {}: unknown key (slice_spacing_mm, max_deviation_mm, [parts.*])", where(source, node), name));
    }
  }
  if (Status ok = lod.validate(); !ok) return fail(ok.error().context(source));
  return lod;
}

Result<LevelOfDetail> loadLevelOfDetail(const std::filesystem::path& path, const LevelOfDetail& defaults) {
  auto text = readFile(path);
  if (!text) return fail(text.error());
  return parseLevelOfDetail(*text, path.string(), defaults);
}

}  // namespace scanstation::body
