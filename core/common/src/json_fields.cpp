#include "scanstation/common/json_fields.hpp"

#include <cmath>

namespace scanstation {

namespace {

// Finds where and why a text is not JSON. nlohmann's DOM parser, asked not to throw, only says
// that it failed; the SAX parser reports the byte offset and the reason.
struct JsonErrorFinder final : nlohmann::json::json_sax_t {
  std::size_t byte = 0;
  std::string reason;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::json::exception& e) override {
    byte = position;
    reason = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " tag: the operator needs the words after it.
    if (const auto end = reason.find("] "); reason.starts_with("[json.exception.") && end != std::string::npos) reason.erase(0, end + 2);
    return false;
  }
};

}  // namespace

Result<nlohmann::json> parseJson(std::string_view text) {
  nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (!doc.is_discarded()) return doc;
  JsonErrorFinder finder;
  nlohmann::json::sax_parse(text.begin(), text.end(), &finder);
  return fail(ErrorCode::InvalidInput, "not valid JSON at byte " + std::to_string(finder.byte) + ": " + finder.reason);
}

Result<JsonFields> JsonFields::of(const nlohmann::json& value, std::string path) {
  if (!value.is_object()) return fail(ErrorCode::InvalidInput, (path.empty() ? "document" : path) + ": must be an object");
  return JsonFields(&value, std::move(path));
}

Result<const nlohmann::json*> JsonFields::field(const std::string& key) const {
  const auto it = object_->find(key);
  if (it == object_->end()) return fail(wrong(key, "missing"));
  return &*it;
}

Result<double> JsonFields::number(const std::string& key) const {
  auto f = field(key);
  if (!f) return fail(f.error());
  if (!(*f)->is_number()) return fail(wrong(key, "must be a number"));
  const double v = (*f)->get<double>();
  if (!std::isfinite(v)) return fail(wrong(key, "must be finite"));
  return v;
}

Result<std::int64_t> JsonFields::integer(const std::string& key, std::int64_t min, std::int64_t max) const {
  auto f = field(key);
  if (!f) return fail(f.error());
  if (!(*f)->is_number_integer()) return fail(wrong(key, "must be a whole number"));
  const auto v = (*f)->is_number_unsigned() && (*f)->get<std::uint64_t>() > std::uint64_t(INT64_MAX)
                     ? max + 1
                     : (*f)->get<std::int64_t>();
  if (v < min || v > max)
    return fail(wrong(key, "must be in " + std::to_string(min) + ".." + std::to_string(max)));
  return v;
}

Result<std::string> JsonFields::string(const std::string& key) const {
  auto f = field(key);
  if (!f) return fail(f.error());
  if (!(*f)->is_string()) return fail(wrong(key, "must be a string"));
  return (*f)->get<std::string>();
}

Result<JsonFields> JsonFields::object(const std::string& key) const {
  auto f = field(key);
  if (!f) return fail(f.error());
  return of(**f, pathOf(key));
}

Result<std::vector<const nlohmann::json*>> JsonFields::array(const std::string& key) const {
  auto f = field(key);
  if (!f) return fail(f.error());
  if (!(*f)->is_array()) return fail(wrong(key, "must be an array"));
  std::vector<const nlohmann::json*> out;
  for (const auto& item : **f) out.push_back(&item);
  return out;
}

Result<std::vector<double>> JsonFields::numbers(const std::string& key, std::size_t count) const {
  auto items = array(key);
  if (!items) return fail(items.error());
  if (items->size() != count) return fail(wrong(key, "must hold " + std::to_string(count) + " numbers"));
  std::vector<double> out;
  for (const auto* item : *items) {
    if (!item->is_number() || !std::isfinite(item->get<double>()))
      return fail(wrong(key, "must hold " + std::to_string(count) + " finite numbers"));
    out.push_back(item->get<double>());
  }
  return out;
}

}  // namespace scanstation
