// JSON text for the project's input files (constraint files, roles files, joint limits): parsing
// with errors that carry line and column, and value descriptions for "expected X, found Y"
// messages. Files are read with io::ReadWholeFile.
//
// JSON dialect: strict RFC 8259 as nlohmann 3.11 parses it by default: no comments, no trailing
// commas. A duplicate key in one object is an error too (nlohmann would silently keep the last).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace mwarp::json_text {

// Parses `text`. Broken JSON throws InputError(source, line, column, message) where line and column
// (1-based) locate the offending byte and the message says what was expected and what was found.
nlohmann::json ParseJsonText(std::string_view text, const std::string& source);

// "number 3", "string \"abc\"", "array", "object", "boolean", "null": what a value is, for
// "expected X, found Y" messages. Long strings are shortened.
std::string Describe(const nlohmann::json& value);

}  // namespace mwarp::json_text
