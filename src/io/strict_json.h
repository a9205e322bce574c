// Strict JSON parsing for the project's readers. nlohmann's SAX interface
// builds the document: no exceptions for bad input, the byte position of a
// syntax error, and a key given twice in one object caught (nlohmann's own
// DOM parser silently keeps the last one).
#ifndef PROBECAL_SRC_IO_STRICT_JSON_H_
#define PROBECAL_SRC_IO_STRICT_JSON_H_

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace probecal::internal {

// Why ParseStrictJson failed: either `duplicate_key` is set or the syntax
// error is described by `line_column` and `message`.
struct StrictJsonError {
  // The key path of a key given twice, e.g. "residuals.rms" or
  // "solver.stages[0].cost".
  std::string duplicate_key;
  // "line:column" of the byte the parser stopped at (the column counts
  // characters, not UTF-8 continuation bytes).
  std::string line_column;
  // nlohmann's message without its "[json.exception...] parse error at
  // line 1, column 2: " prefix.
  std::string message;
};

// Parses `text` (one JSON value, nothing after it) into `doc`. On failure
// returns false with `error` filled in; `doc` is then unspecified. json's
// allocations may throw std::bad_alloc: callers at a boundary catch it.
bool ParseStrictJson(std::string_view text, nlohmann::json* doc,
                     StrictJsonError* error);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_STRICT_JSON_H_
