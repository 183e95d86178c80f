#include "openapi_schema.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace scanstation::test {
namespace {

bool hasType(const nlohmann::json& value, const std::string& type) {
  if (type == "object") return value.is_object();
  if (type == "array") return value.is_array();
  if (type == "string") return value.is_string();
  if (type == "integer") return value.is_number_integer();
  if (type == "number") return value.is_number();
  if (type == "boolean") return value.is_boolean();
  return false;
}

std::string lower(std::string text) {
  for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

}  // namespace

const OpenApiDocument& OpenApiDocument::get() {
  static const OpenApiDocument document = [] {
    std::ifstream in(SCANSTATION_SOURCE_DIR "/docs/api/openapi.json");
    std::stringstream text;
    text << in.rdbuf();
    auto parsed = nlohmann::json::parse(text.str(), nullptr, false);
    if (parsed.is_discarded()) throw std::runtime_error("docs/api/openapi.json: not JSON");
    return OpenApiDocument(std::move(parsed));
  }();
  return document;
}

const nlohmann::json* OpenApiDocument::responseSchema(const std::string& method, const std::string& path,
                                                      int status) const {
  const auto& paths = document_["paths"];
  if (!paths.contains(path)) return nullptr;
  const auto& operation = paths[path];
  if (!operation.contains(lower(method))) return nullptr;
  const auto& responses = operation[lower(method)]["responses"];
  const std::string code = std::to_string(status);
  if (!responses.contains(code)) return nullptr;
  const auto& response = responses[code];
  if (!response.contains("content") || !response["content"].contains("application/json")) return nullptr;
  return &response["content"]["application/json"]["schema"];
}

const nlohmann::json& OpenApiDocument::resolve(const nlohmann::json& schema) const {
  if (!schema.contains("$ref")) return schema;
  const std::string ref = schema["$ref"];
  return resolve(document_.at(nlohmann::json::json_pointer(ref.substr(1))));
}

std::vector<std::string> OpenApiDocument::problems(const nlohmann::json& schemaIn, const nlohmann::json& value,
                                                   const std::string& where) const {
  const nlohmann::json& schema = resolve(schemaIn);
  const std::string at = where.empty() ? "(body)" : where;
  std::vector<std::string> found;
  if (value.is_null() && schema.value("nullable", false)) return found;
  if (schema.contains("allOf"))
    for (const auto& part : schema["allOf"]) {
      auto more = problems(part, value, where);
      found.insert(found.end(), more.begin(), more.end());
    }
  if (schema.contains("type") && !hasType(value, schema["type"])) {
    found.push_back(at + ": " + value.dump() + " is not of type " + schema["type"].get<std::string>());
    return found;
  }
  if (schema.contains("enum") && std::ranges::find(schema["enum"], value) == schema["enum"].end())
    found.push_back(at + ": " + value.dump() + " is not one of " + schema["enum"].dump());
  if (value.is_number()) {
    if (schema.contains("minimum") && value.get<double>() < schema["minimum"].get<double>())
      found.push_back(at + ": " + value.dump() + " is below " + schema["minimum"].dump());
    if (schema.contains("maximum") && value.get<double>() > schema["maximum"].get<double>())
      found.push_back(at + ": " + value.dump() + " is above " + schema["maximum"].dump());
  }
  if (value.is_object()) {
    for (const auto& key : schema.value("required", nlohmann::json::array()))
      if (!value.contains(key.get<std::string>())) found.push_back(at + ": has no '" + key.get<std::string>() + "'");
    const auto properties = schema.value("properties", nlohmann::json::object());
    for (const auto& [key, item] : value.items()) {
      const std::string inner = where.empty() ? key : where + "." + key;
      std::vector<std::string> more;
      if (properties.contains(key))
        more = problems(properties[key], item, inner);
      else if (schema.contains("additionalProperties") && schema["additionalProperties"].is_object())
        more = problems(schema["additionalProperties"], item, inner);
      found.insert(found.end(), more.begin(), more.end());
    }
  }
  if (value.is_array() && schema.contains("items"))
    for (std::size_t i = 0; i < value.size(); ++i) {
      auto more = problems(schema["items"], value[i], at + "[" + std::to_string(i) + "]");
      found.insert(found.end(), more.begin(), more.end());
    }
  return found;
}

::testing::AssertionResult conformsToApi(const std::string& method, const std::string& path, int status,
                                         const std::string& body) {
  const OpenApiDocument& api = OpenApiDocument::get();
  const nlohmann::json* schema = api.responseSchema(method, path, status);
  if (schema == nullptr)
    return ::testing::AssertionFailure() << "docs/api/openapi.json has no JSON response " << status << " for " << method
                                         << " " << path;
  const auto value = nlohmann::json::parse(body, nullptr, false);
  if (value.is_discarded()) return ::testing::AssertionFailure() << method << " " << path << ": not JSON: " << body;
  const auto found = api.problems(*schema, value);
  if (found.empty()) return ::testing::AssertionSuccess();
  auto failure = ::testing::AssertionFailure() << method << " " << path << " " << status << " breaks the API document:";
  for (const auto& p : found) failure << "\n  " << p;
  return failure;
}

}  // namespace scanstation::test
