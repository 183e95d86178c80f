#pragma once
// Typed, checked access to the fields of a JSON object, for the loaders of the project's own
// formats: every failure names the field by its path ("heads[2].camera.fx: must be a number").

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "scanstation/common/error.hpp"

namespace scanstation {

// The JSON document in `text`, or where and why it is not JSON ("not valid JSON at byte 12:
// syntax error while parsing value - invalid literal; last read: 'NaN'").
Result<nlohmann::json> parseJson(std::string_view text);

class JsonFields {
 public:
  // Fails unless `value` is an object.
  static Result<JsonFields> of(const nlohmann::json& value, std::string path);

  bool has(const std::string& key) const { return object_->contains(key); }
  std::string pathOf(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }

  Result<double> number(const std::string& key) const;
  Result<std::int64_t> integer(const std::string& key, std::int64_t min, std::int64_t max) const;
  Result<std::string> string(const std::string& key) const;
  Result<JsonFields> object(const std::string& key) const;
  // The elements of an array field; `path` of each is "key[i]".
  Result<std::vector<const nlohmann::json*>> array(const std::string& key) const;
  Result<std::vector<double>> numbers(const std::string& key, std::size_t count) const;

 private:
  JsonFields(const nlohmann::json* object, std::string path) : object_(object), path_(std::move(path)) {}
  Result<const nlohmann::json*> field(const std::string& key) const;
  Error wrong(const std::string& key, const std::string& what) const {
    return Error{ErrorCode::InvalidInput, pathOf(key) + ": " + what};
  }
  const nlohmann::json* object_;
  std::string path_;
};

}  // namespace scanstation
