#pragma once
// docs/api/openapi.json, as the tests hold the daemon to it: each response a test gets is
// checked against the schema documented for its path, method and status (types, required
// fields, enums, ranges; $ref, allOf, nullable, items, additionalProperties).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace scanstation::test {

class OpenApiDocument {
 public:
  // Loads the repository's document; throws std::runtime_error when it cannot be parsed.
  static const OpenApiDocument& get();

  const nlohmann::json& json() const { return document_; }
  // The JSON schema of that response, or null when the document has none.
  const nlohmann::json* responseSchema(const std::string& method, const std::string& path, int status) const;
  // Every way `value` breaks `schema` ("scan.state: 'x' is not one of ..."); empty when it conforms.
  std::vector<std::string> problems(const nlohmann::json& schema, const nlohmann::json& value,
                                    const std::string& where = "") const;

 private:
  explicit OpenApiDocument(nlohmann::json document) : document_(std::move(document)) {}
  const nlohmann::json& resolve(const nlohmann::json& schema) const;
  nlohmann::json document_;
};

// For EXPECT_TRUE: `body` (the response's text) is JSON and conforms to the documented response.
::testing::AssertionResult conformsToApi(const std::string& method, const std::string& path, int status,
                                         const std::string& body);

}  // namespace scanstation::test
