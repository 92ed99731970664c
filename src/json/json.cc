#include "json/json.h"

#include <set>
#include <vector>

#include "core/error.h"

namespace mwarp::json_text {

std::string Describe(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::string: {
      std::string s = value.get<std::string>();
      if (s.size() > 40) {
        std::size_t cut = 37;  // not inside a UTF-8 sequence (continuation bytes are 10xxxxxx)
        while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
        s = s.substr(0, cut) + "...";
      }
      // Invalid UTF-8 (possible only in names from a BVH file) is shown as U+FFFD.
      return "string " +
             nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
    case nlohmann::json::value_t::array:
      return "an array of " + std::to_string(value.size());
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float:
      return value.dump();
    default:
      return "an unsupported value";
  }
}

namespace {

// Tracks the JSON path of the value being parsed, to name duplicate keys.
struct PathFrame {
  bool is_array = false;
  int index = -1;              // arrays: index of the element being parsed
  std::string key;             // objects: key of the member being parsed
  std::set<std::string> keys;  // objects: keys seen so far
};

std::string PathOf(const std::vector<PathFrame>& stack) {
  std::string path;
  for (const PathFrame& f : stack) {
    if (f.is_array) {
      path += '[' + std::to_string(f.index) + ']';
    } else {
      if (!path.empty()) path += '.';
      path += f.key;
    }
  }
  return path;
}

}  // namespace

nlohmann::json ParseJsonText(std::string_view text, const std::string& source) {
  std::vector<PathFrame> stack;
  auto callback = [&](int /*depth*/, nlohmann::json::parse_event_t event,
                      nlohmann::json& parsed) -> bool {
    using E = nlohmann::json::parse_event_t;
    switch (event) {
      case E::object_start:
      case E::array_start:
        if (!stack.empty() && stack.back().is_array) ++stack.back().index;
        stack.push_back(PathFrame{event == E::array_start, -1, {}, {}});
        break;
      case E::object_end:
      case E::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case E::key: {
        PathFrame& top = stack.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw InputError(source, 0, 0, PathOf(stack) + ": duplicate key");
        }
        break;
      }
      case E::value:
        if (!stack.empty() && stack.back().is_array) ++stack.back().index;
        break;
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text.begin(), text.end(), callback, /*allow_exceptions=*/true,
                                 /*ignore_comments=*/false);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte counts the bytes read, the offending one included (1-based); clamp for end of input.
    std::size_t index = e.byte == 0 ? 0 : e.byte - 1;
    if (index > text.size()) index = text.size();
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < index; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    const int column = static_cast<int>(index - line_start) + 1;
    // nlohmann: "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error
    // while parsing value - invalid literal; last read: 'tru,'; expected ..." -> keep what follows
    // the location, which says what was expected and what was read.
    std::string what = e.what();
    std::size_t pos = what.find("column ");
    if (pos != std::string::npos) pos = what.find(": ", pos);
    std::string detail = pos == std::string::npos ? what : what.substr(pos + 2);
    throw InputError(source, line, column, "invalid JSON: " + detail);
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond double range: "[json.exception.out_of_range.406] number overflow parsing
    // '1e999'". nlohmann gives no position, so locate the first occurrence of the number.
    std::string what = e.what();
    std::size_t open = what.find('\'');
    std::size_t close = open == std::string::npos ? open : what.find('\'', open + 1);
    int line = 0, column = 0;
    if (close != std::string::npos) {
      const std::size_t at = text.find(what.substr(open + 1, close - open - 1));
      if (at != std::string_view::npos) {
        line = 1;
        std::size_t line_start = 0;
        for (std::size_t i = 0; i < at; ++i) {
          if (text[i] == '\n') {
            ++line;
            line_start = i + 1;
          }
        }
        column = static_cast<int>(at - line_start) + 1;
      }
    }
    std::size_t pos = what.find("] ");
    throw InputError(source, line, column,
                     "invalid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)) +
                         " (beyond the range of a double)");
  }
}

}  // namespace mwarp::json_text
