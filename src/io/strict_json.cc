#include "io/strict_json.h"

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace probecal::internal {
namespace {

using nlohmann::json;

// Builds the document through nlohmann's SAX interface. json's allocations
// may throw std::bad_alloc; the reader's boundary turns it into a Status.
// NOLINTNEXTLINE(bugprone-exception-escape)
class StrictDomBuilder {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  bool null() { return Value(json(nullptr)); }
  bool boolean(bool v) { return Value(json(v)); }
  bool number_integer(number_integer_t v) { return Value(json(v)); }
  bool number_unsigned(number_unsigned_t v) { return Value(json(v)); }
  bool number_float(number_float_t v, const string_t& /*text*/) {
    return Value(json(v));
  }
  bool string(string_t& v) { return Value(json(std::move(v))); }
  // Not in JSON text. A member: nlohmann's SAX interface calls it so.
  // NOLINTNEXTLINE(readability-convert-member-functions-to-static)
  bool binary(binary_t& /*v*/) { return false; }
  bool start_object(std::size_t /*size*/) { return Open(json::object()); }
  bool start_array(std::size_t /*size*/) { return Open(json::array()); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(string_t& name) {
    json& object = *stack_.back();
    if (object.contains(name)) {
      duplicate_key_ = Path() + (Path().empty() ? "" : ".") + name;
      return false;
    }
    key_ = std::move(name);
    return true;
  }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const json::exception& error) {
    error_position_ = position;
    error_message_ = error.what();
    return false;
  }

  json& root() { return root_; }
  const std::string& duplicate_key() const { return duplicate_key_; }
  std::size_t error_position() const { return error_position_; }
  const std::string& error_message() const { return error_message_; }

 private:
  bool Value(json&& value) {
    Add(std::move(value));
    return true;
  }
  // Places `value` in the open container (or as the root); returns it.
  json* Add(json&& value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    json& parent = *stack_.back();
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    json& slot = parent[key_];
    slot = std::move(value);
    return &slot;
  }
  bool Open(json&& container) {
    std::string segment;
    if (!stack_.empty()) {
      segment = stack_.back()->is_array()
                    ? "[" + std::to_string(stack_.back()->size()) + "]"
                    : (path_.size() > 1 ? "." : "") + key_;
    }
    stack_.push_back(Add(std::move(container)));
    path_.push_back(std::move(segment));
    return true;
  }
  bool Close() {
    stack_.pop_back();
    path_.pop_back();
    return true;
  }
  std::string Path() const {
    std::string path;
    for (const std::string& segment : path_) path += segment;
    return path;
  }

  json root_;
  std::vector<json*> stack_;       // Open containers, innermost last.
  std::vector<std::string> path_;  // Their segments of the key path.
  std::string key_;
  std::string duplicate_key_;
  std::size_t error_position_ = 0;
  std::string error_message_;
};

// nlohmann's messages start "[json.exception.parse_error.101] parse error at
// line 1, column 2: "; the position is given our way instead.
std::string StripNlohmannPrefix(std::string message) {
  if (!message.empty() && message.front() == '[') {
    const std::size_t close = message.find("] ");
    if (close != std::string::npos) message.erase(0, close + 2);
  }
  if (message.rfind("parse error", 0) == 0) {
    const std::size_t colon = message.find(": ");
    if (colon != std::string::npos) message.erase(0, colon + 2);
  }
  return message;
}

// "line:column" of the byte nlohmann stopped at (`position` bytes read; the
// column counts characters, not UTF-8 continuation bytes).
std::string LineColumn(std::string_view text, std::size_t position) {
  const std::size_t at = std::min(position > 0 ? position - 1 : 0, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace

bool ParseStrictJson(std::string_view text, json* doc, StrictJsonError* error) {
  StrictDomBuilder builder;
  if (json::sax_parse(text.data(), text.data() + text.size(), &builder)) {
    *doc = std::move(builder.root());
    return true;
  }
  *error = StrictJsonError();
  if (!builder.duplicate_key().empty()) {
    error->duplicate_key = builder.duplicate_key();
  } else {
    error->line_column = LineColumn(text, builder.error_position());
    error->message = StripNlohmannPrefix(builder.error_message());
  }
  return false;
}

}  // namespace probecal::internal
