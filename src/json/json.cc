#include "json/json.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <unordered_set>

namespace mwarp::json_text {

using detail::Node;
using Kind = detail::Node::Kind;

namespace {

// How many bytes of input a message quotes at most ("last read: '...'").
constexpr std::size_t kMaxQuoted = 40;

// An object with more members than this finds duplicate keys with a hash set, not by comparing
// with every earlier key.
constexpr std::uint32_t kLinearKeyScan = 8;

// 1-based line and column of byte `index` of `text` (index == size: the position after the end).
std::pair<int, int> LineColumn(std::string_view text, std::size_t index) {
  if (index > text.size()) index = text.size();
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < index; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return {line, static_cast<int>(index - line_start) + 1};
}

// Length of the well-formed UTF-8 sequence at the start of `s` (RFC 3629: no overlong forms, no
// surrogates, nothing beyond U+10FFFF), or 0 when it is ill-formed. `bad` gets the offset of the
// first byte that makes it so.
std::size_t Utf8Length(std::string_view s, std::size_t* bad) {
  const auto b = static_cast<unsigned char>(s[0]);
  std::size_t len = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // range of the second byte
  if (b < 0x80) return 1;
  if (b >= 0xC2 && b <= 0xDF) {
    len = 2;
  } else if (b >= 0xE0 && b <= 0xEF) {
    len = 3;
    if (b == 0xE0) lo = 0xA0;
    if (b == 0xED) hi = 0x9F;
  } else if (b >= 0xF0 && b <= 0xF4) {
    len = 4;
    if (b == 0xF0) lo = 0x90;
    if (b == 0xF4) hi = 0x8F;
  } else {
    *bad = 0;
    return 0;
  }
  for (std::size_t k = 1; k < len; ++k) {
    if (k >= s.size()) {
      *bad = k;
      return 0;
    }
    const auto c = static_cast<unsigned char>(s[k]);
    if (k == 1 ? (c < lo || c > hi) : (c & 0xC0) != 0x80) {
      *bad = k;
      return 0;
    }
  }
  return len;
}

// Input bytes for a message: control characters as <U+001F>, bytes that are not well-formed UTF-8
// as \xNN, the rest as they are.
std::string Quote(std::string_view s) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t bad = 0;
    const std::size_t len = b < 0x20 ? 0 : Utf8Length(s.substr(i), &bad);
    if (b < 0x20) {
      out += "<U+00";
      out += kHex[b >> 4];
      out += kHex[b & 0xF];
      out += '>';
      ++i;
    } else if (len == 0) {
      out += "\\x";
      out += kHex[b >> 4];
      out += kHex[b & 0xF];
      ++i;
    } else {
      out.append(s.substr(i, len));
      i += len;
    }
  }
  return out;
}

const char* ControlCharacterMessage(unsigned char c) {
  static constexpr const char* kMessages[32] = {
      "invalid string: control character U+0000 (NUL) must be escaped to \\u0000",
      "invalid string: control character U+0001 (SOH) must be escaped to \\u0001",
      "invalid string: control character U+0002 (STX) must be escaped to \\u0002",
      "invalid string: control character U+0003 (ETX) must be escaped to \\u0003",
      "invalid string: control character U+0004 (EOT) must be escaped to \\u0004",
      "invalid string: control character U+0005 (ENQ) must be escaped to \\u0005",
      "invalid string: control character U+0006 (ACK) must be escaped to \\u0006",
      "invalid string: control character U+0007 (BEL) must be escaped to \\u0007",
      "invalid string: control character U+0008 (BS) must be escaped to \\u0008 or \\b",
      "invalid string: control character U+0009 (HT) must be escaped to \\u0009 or \\t",
      "invalid string: control character U+000A (LF) must be escaped to \\u000A or \\n",
      "invalid string: control character U+000B (VT) must be escaped to \\u000B",
      "invalid string: control character U+000C (FF) must be escaped to \\u000C or \\f",
      "invalid string: control character U+000D (CR) must be escaped to \\u000D or \\r",
      "invalid string: control character U+000E (SO) must be escaped to \\u000E",
      "invalid string: control character U+000F (SI) must be escaped to \\u000F",
      "invalid string: control character U+0010 (DLE) must be escaped to \\u0010",
      "invalid string: control character U+0011 (DC1) must be escaped to \\u0011",
      "invalid string: control character U+0012 (DC2) must be escaped to \\u0012",
      "invalid string: control character U+0013 (DC3) must be escaped to \\u0013",
      "invalid string: control character U+0014 (DC4) must be escaped to \\u0014",
      "invalid string: control character U+0015 (NAK) must be escaped to \\u0015",
      "invalid string: control character U+0016 (SYN) must be escaped to \\u0016",
      "invalid string: control character U+0017 (ETB) must be escaped to \\u0017",
      "invalid string: control character U+0018 (CAN) must be escaped to \\u0018",
      "invalid string: control character U+0019 (EM) must be escaped to \\u0019",
      "invalid string: control character U+001A (SUB) must be escaped to \\u001A",
      "invalid string: control character U+001B (ESC) must be escaped to \\u001B",
      "invalid string: control character U+001C (FS) must be escaped to \\u001C",
      "invalid string: control character U+001D (GS) must be escaped to \\u001D",
      "invalid string: control character U+001E (RS) must be escaped to \\u001E",
      "invalid string: control character U+001F (US) must be escaped to \\u001F",
  };
  return kMessages[c];
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void AppendUtf8(std::uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

// For a number (JSON grammar) whose value is beyond the range of a double: whether it is too large
// (rather than too small). Its decimal order of magnitude decides: the exponent plus the number of
// integer digits from the first non-zero one, or minus the zeros that follow the point.
bool Overflows(std::string_view number) {
  std::size_t i = number[0] == '-' ? 1 : 0;
  long long order = 0;
  bool significant = false;
  for (; i < number.size() && number[i] >= '0' && number[i] <= '9'; ++i) {
    significant = significant || number[i] != '0';
    if (significant) ++order;
  }
  if (i < number.size() && number[i] == '.') {
    for (++i; i < number.size() && number[i] >= '0' && number[i] <= '9'; ++i) {
      if (!significant && number[i] == '0') --order;
      significant = significant || number[i] != '0';
    }
  }
  long long exponent = 0;
  if (i < number.size() && (number[i] == 'e' || number[i] == 'E')) {
    ++i;
    const bool negative = i < number.size() && number[i] == '-';
    if (i < number.size() && (number[i] == '+' || number[i] == '-')) ++i;
    for (; i < number.size(); ++i) {
      if (exponent < 1'000'000'000) exponent = exponent * 10 + (number[i] - '0');
    }
    if (negative) exponent = -exponent;
  }
  return order + exponent > 0;
}

// a == b for short strings such as keys, without a call to memcmp (most keys differ in length or
// in their first bytes).
inline bool SameKey(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) return false;
  }
  return true;
}

bool IsSpace(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

// End of the subtree that starts at node `i`.
std::uint32_t SubtreeEnd(const std::vector<Node>& nodes, std::uint32_t i) {
  const Kind k = nodes[i].kind;
  return k == Kind::kArray || k == Kind::kObject ? nodes[i].end : i + 1;
}

std::string_view KeyOf(const std::vector<Node>& nodes, const std::string& strings,
                       std::uint32_t key_node) {
  const Node& n = nodes[key_node];
  return std::string_view(strings).substr(n.end, n.size);
}

// The JSON path of node `i`; with `last_key`, of that key of the object `i`.
std::string PathOf(const std::vector<Node>& nodes, const std::string& strings, std::uint32_t i,
                   std::optional<std::string_view> last_key = std::nullopt) {
  // Segments from the innermost out: a key (its node) or an array position.
  std::vector<std::pair<std::uint32_t, std::size_t>> segments;  // (key node or kNoParent, index)
  for (std::uint32_t j = i; nodes[j].parent != Node::kNoParent; j = nodes[j].parent) {
    const std::uint32_t p = nodes[j].parent;
    if (nodes[p].kind == Kind::kObject) {
      segments.emplace_back(j - 1, 0);  // a member's key node precedes its value
    } else {
      std::size_t position = 0;
      for (std::uint32_t c = p + 1; c != j; c = SubtreeEnd(nodes, c)) ++position;
      segments.emplace_back(Node::kNoParent, position);
    }
  }
  std::string path;
  auto add_key = [&](std::string_view key) {
    if (!path.empty()) path += '.';
    path += key;
  };
  for (auto it = segments.rbegin(); it != segments.rend(); ++it) {
    if (it->first != Node::kNoParent) {
      add_key(KeyOf(nodes, strings, it->first));
    } else {
      path += '[';
      path += std::to_string(it->second);
      path += ']';
    }
  }
  if (last_key) add_key(*last_key);
  return path;
}

}  // namespace

// The parser: one pass over the text with an explicit stack of open containers.
class Parser {
 public:
  Parser(std::string_view text, const std::string& source, Document* doc)
      : text_(text), p_(text.data()), end_(text.data() + text.size()), doc_(doc), source_(source) {
    doc_->source_ = source;
    // About one value per 4 bytes in dense files (the vector grows past that if needed).
    doc_->nodes_.reserve(text.size() / 4 + 4);
  }

  void Run() {
    if (text_.size() >= 0xFFFFFFFFu) {
      throw InputError(source_, 0, 0,
                       "invalid JSON: the text is " + std::to_string(text_.size()) +
                           " bytes long; at most 4294967294 bytes are read");
    }
    SkipBom();
    std::vector<std::uint32_t> stack;  // open arrays and objects
    while (true) {
      // A value is expected here.
      SkipSpace();
      if (p_ < end_ && (*p_ == '[' || *p_ == '{')) {
        const bool is_object = *p_ == '{';
        if (stack.size() >= static_cast<std::size_t>(kMaxDepth)) {
          Throw(p_, std::string("nesting too deep: expected at most ") + std::to_string(kMaxDepth) +
                        " levels of arrays and objects, found '" + *p_ + "' at level " +
                        std::to_string(kMaxDepth + 1));
        }
        ++p_;
        stack.push_back(Push(is_object ? Kind::kObject : Kind::kArray, Parent(stack)));
        SkipSpace();
        if (is_object) {
          if (p_ < end_ && *p_ == '}') {
            ++p_;
            Close(&stack);
          } else {
            ReadKey(stack.back());
            continue;
          }
        } else if (p_ < end_ && *p_ == ']') {
          ++p_;
          Close(&stack);
        } else {
          continue;
        }
      } else {
        ReadScalar(Parent(stack));
      }
      // A value is complete: close containers, or go on to the next element or member.
      while (true) {
        SkipSpace();
        if (stack.empty()) {
          if (p_ != end_) Unexpected(p_, "value", "end of input", true);
          return;
        }
        Node& top = doc_->nodes_[stack.back()];
        ++top.size;
        const bool is_object = top.kind == Kind::kObject;
        if (p_ < end_ && *p_ == ',') {
          ++p_;
          if (is_object) ReadKey(stack.back());
          break;
        }
        if (p_ < end_ && *p_ == (is_object ? '}' : ']')) {
          ++p_;
          Close(&stack);
          continue;
        }
        if (is_object) {
          Unexpected(p_, "object", "'}'", true);
        } else {
          Unexpected(p_, "array", "']'", true);
        }
      }
    }
  }

 private:
  static std::uint32_t Parent(const std::vector<std::uint32_t>& stack) {
    return stack.empty() ? Node::kNoParent : stack.back();
  }

  std::uint32_t Push(Kind kind, std::uint32_t parent) {
    const auto index = static_cast<std::uint32_t>(doc_->nodes_.size());
    Node n;
    n.kind = kind;
    n.parent = parent;
    doc_->nodes_.push_back(n);
    return index;
  }

  void Close(std::vector<std::uint32_t>* stack) {
    doc_->nodes_[stack->back()].end = static_cast<std::uint32_t>(doc_->nodes_.size());
    stack->pop_back();
    // The closed container is a complete value of its parent: the caller's loop counts it.
  }

  void SkipSpace() {
    while (p_ < end_ && IsSpace(*p_)) ++p_;
  }

  void SkipBom() {
    if (p_ == end_ || static_cast<unsigned char>(*p_) != 0xEF) return;
    static constexpr unsigned char kBom[] = {0xEF, 0xBB, 0xBF};
    for (std::size_t k = 1; k < 3; ++k) {
      if (p_ + k >= end_ || static_cast<unsigned char>(p_[k]) != kBom[k]) {
        LexError(p_, p_ + k, "invalid BOM; must be 0xEF 0xBB 0xBF if given", "value", "", false);
      }
    }
    p_ += 3;
  }

  // ---- errors ----

  [[noreturn]] void Throw(const char* at, const std::string& message) const {
    const auto [line, column] = LineColumn(text_, static_cast<std::size_t>(at - text_.data()));
    throw InputError(source_, line, column, "invalid JSON: " + message);
  }

  // A malformed token from `start`, noticed at byte `at` (end_: at the end of the input).
  [[noreturn]] void LexError(const char* start, const char* at, std::string_view problem,
                             std::string_view context, std::string_view expected,
                             bool with_expected) const {
    const char* last = at < end_ ? at + 1 : end_;
    std::string read(start, static_cast<std::size_t>(last - start));
    std::string quoted;
    if (read.size() > kMaxQuoted) {
      // The last kMaxQuoted bytes, from a character boundary.
      std::size_t cut = read.size() - kMaxQuoted;
      while (cut < read.size() && (static_cast<unsigned char>(read[cut]) & 0xC0) == 0x80) ++cut;
      quoted = "..." + Quote(std::string_view(read).substr(cut));
    } else {
      quoted = Quote(read);
    }
    std::string message = "syntax error while parsing " + std::string(context) + " - " +
                          std::string(problem) + "; last read: '" + quoted + "'";
    if (with_expected) message += "; expected " + std::string(expected);
    Throw(at, message);
  }

  // The token at `at` is not what `context` needs. Names the token ("unexpected ']'") or, when it
  // is malformed itself, says what is wrong with it. `expected_on_lex_error`: nlohmann's wording
  // leaves "; expected ..." out for a malformed token where a value was expected.
  [[noreturn]] void Unexpected(const char* at, std::string_view context, std::string_view expected,
                               bool expected_on_lex_error) {
    std::string_view name;
    if (at == end_) {
      name = "end of input";
    } else {
      switch (*at) {
        case '[':
          name = "'['";
          break;
        case ']':
          name = "']'";
          break;
        case '{':
          name = "'{'";
          break;
        case '}':
          name = "'}'";
          break;
        case ':':
          name = "':'";
          break;
        case ',':
          name = "','";
          break;
        default: {
          // Lex the token to name it; a malformed one throws its own message.
          lex_context_ = context;
          lex_expected_ = expected;
          lex_with_expected_ = expected_on_lex_error;
          p_ = at;
          std::string scratch;
          const char c = *at;
          if (c == '"') {
            ReadString(&scratch);
            name = "string literal";
          } else if (c == '-' || (c >= '0' && c <= '9')) {
            ScanNumber();
            name = "number literal";
          } else if (c == 't' || c == 'f' || c == 'n') {
            ScanLiteral();
            name = c == 't' ? "true literal" : c == 'f' ? "false literal" : "null literal";
          } else {
            LexError(at, at, "invalid literal", context, expected, expected_on_lex_error);
          }
        }
      }
    }
    Throw(at, "syntax error while parsing " + std::string(context) + " - unexpected " +
                  std::string(name) + "; expected " + std::string(expected));
  }

  [[noreturn]] void LexErrorHere(const char* start, const char* at, std::string_view problem) {
    LexError(start, at, problem, lex_context_, lex_expected_, lex_with_expected_);
  }

  // ---- tokens ----

  // A key and its ':' (the parser is after '{' or ',' and white space), for object `object`.
  void ReadKey(std::uint32_t object) {
    SkipSpace();
    if (p_ == end_ || *p_ != '"') Unexpected(p_, "object key", "string literal", true);
    lex_context_ = "object key";
    lex_expected_ = "string literal";
    lex_with_expected_ = true;
    const std::uint32_t key = Push(Kind::kKey, object);
    std::string& strings = doc_->strings_;
    const std::size_t offset = strings.size();
    ReadString(&strings);
    Node& n = doc_->nodes_[key];
    n.end = static_cast<std::uint32_t>(offset);
    n.size = static_cast<std::uint32_t>(strings.size() - offset);
    CheckDuplicate(object, key);
    SkipSpace();
    if (p_ == end_ || *p_ != ':') Unexpected(p_, "object separator", "':'", true);
    ++p_;
  }

  void ReadScalar(std::uint32_t parent) {
    lex_context_ = "value";
    lex_expected_ = "'[', '{', or a literal";
    lex_with_expected_ = false;
    if (p_ == end_) Unexpected(p_, "value", "'[', '{', or a literal", false);
    const char c = *p_;
    if (c == '"') {
      const std::uint32_t i = Push(Kind::kString, parent);
      std::string& strings = doc_->strings_;
      const std::size_t offset = strings.size();
      ReadString(&strings);
      Node& n = doc_->nodes_[i];
      n.end = static_cast<std::uint32_t>(offset);
      n.size = static_cast<std::uint32_t>(strings.size() - offset);
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      ReadNumber(parent);
    } else if (c == 't' || c == 'f' || c == 'n') {
      ScanLiteral();
      Push(c == 't' ? Kind::kTrue : c == 'f' ? Kind::kFalse : Kind::kNull, parent);
    } else if (c == ']' || c == '}' || c == ',' || c == ':') {
      Unexpected(p_, "value", "'[', '{', or a literal", false);
    } else {
      LexErrorHere(p_, p_, "invalid literal");
    }
  }

  void ScanLiteral() {
    const char* start = p_;
    const std::string_view word = *p_ == 't' ? "true" : *p_ == 'f' ? "false" : "null";
    for (std::size_t k = 0; k < word.size(); ++k) {
      if (p_ + k >= end_) LexErrorHere(start, end_, "invalid literal");
      if (p_[k] != word[k]) LexErrorHere(start, p_ + k, "invalid literal");
    }
    p_ += word.size();
  }

  // The string at p_ (which is '"'), decoded onto *out; p_ ends after the closing quote.
  void ReadString(std::string* out) {
    const char* start = p_;
    ++p_;
    while (true) {
      const char* run = p_;
      while (p_ < end_) {
        const auto b = static_cast<unsigned char>(*p_);
        if (b < 0x20 || b == '"' || b == '\\' || b >= 0x80) break;
        ++p_;
      }
      out->append(run, static_cast<std::size_t>(p_ - run));
      if (p_ == end_) LexErrorHere(start, end_, "invalid string: missing closing quote");
      const auto b = static_cast<unsigned char>(*p_);
      if (b == '"') {
        ++p_;
        return;
      }
      if (b < 0x20) LexErrorHere(start, p_, ControlCharacterMessage(b));
      if (b == '\\') {
        ReadEscape(start, out);
        continue;
      }
      std::size_t bad = 0;
      const std::size_t len =
          Utf8Length(std::string_view(p_, static_cast<std::size_t>(end_ - p_)), &bad);
      if (len == 0) {
        LexErrorHere(start, p_ + bad < end_ ? p_ + bad : end_,
                     "invalid string: ill-formed UTF-8 byte");
      }
      out->append(p_, len);
      p_ += len;
    }
  }

  // Four hex digits at p_ (after "\u"), or a lexing error.
  std::uint32_t ReadHex4(const char* start) {
    std::uint32_t cp = 0;
    for (int k = 0; k < 4; ++k) {
      const int d = p_ < end_ ? HexDigit(*p_) : -1;
      if (d < 0) {
        LexErrorHere(start, p_ < end_ ? p_ : end_,
                     "invalid string: '\\u' must be followed by 4 hex digits");
      }
      cp = cp * 16 + static_cast<std::uint32_t>(d);
      ++p_;
    }
    return cp;
  }

  void ReadEscape(const char* start, std::string* out) {
    ++p_;  // the backslash
    if (p_ == end_) LexErrorHere(start, end_, "invalid string: missing closing quote");
    const char c = *p_;
    char plain = 0;
    switch (c) {
      case '"':
        plain = '"';
        break;
      case '\\':
        plain = '\\';
        break;
      case '/':
        plain = '/';
        break;
      case 'b':
        plain = '\b';
        break;
      case 'f':
        plain = '\f';
        break;
      case 'n':
        plain = '\n';
        break;
      case 'r':
        plain = '\r';
        break;
      case 't':
        plain = '\t';
        break;
      case 'u':
        break;
      default:
        LexErrorHere(start, p_, "invalid string: forbidden character after backslash");
    }
    if (c != 'u') {
      out->push_back(plain);
      ++p_;
      return;
    }
    ++p_;
    std::uint32_t cp = ReadHex4(start);
    if (cp >= 0xDC00 && cp <= 0xDFFF) {
      LexErrorHere(start, p_ - 1,
                   "invalid string: surrogate U+DC00..U+DFFF must follow U+D800..U+DBFF");
    }
    if (cp >= 0xD800 && cp <= 0xDBFF) {
      const char* expected_low =
          "invalid string: surrogate U+D800..U+DBFF must be followed by U+DC00..U+DFFF";
      if (p_ >= end_ || *p_ != '\\') LexErrorHere(start, p_ < end_ ? p_ : end_, expected_low);
      ++p_;
      if (p_ >= end_ || *p_ != 'u') LexErrorHere(start, p_ < end_ ? p_ : end_, expected_low);
      ++p_;
      const std::uint32_t low = ReadHex4(start);
      if (low < 0xDC00 || low > 0xDFFF) LexErrorHere(start, p_ - 1, expected_low);
      cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
    }
    AppendUtf8(cp, out);
  }

  // The extent of the number at p_ per the JSON grammar; p_ ends after it. Returns whether it
  // has a fraction or an exponent.
  bool ScanNumber() {
    const char* start = p_;
    auto digit = [&](const char* q) { return q < end_ && *q >= '0' && *q <= '9'; };
    bool is_float = false;
    if (*p_ == '-') {
      ++p_;
      if (!digit(p_))
        LexErrorHere(start, p_ < end_ ? p_ : end_, "invalid number; expected digit after '-'");
    }
    if (*p_ == '0') {
      ++p_;
    } else {
      while (digit(p_)) ++p_;
    }
    if (p_ < end_ && *p_ == '.') {
      is_float = true;
      ++p_;
      if (!digit(p_))
        LexErrorHere(start, p_ < end_ ? p_ : end_, "invalid number; expected digit after '.'");
      while (digit(p_)) ++p_;
    }
    if (p_ < end_ && (*p_ == 'e' || *p_ == 'E')) {
      is_float = true;
      ++p_;
      if (p_ < end_ && (*p_ == '+' || *p_ == '-')) {
        ++p_;
        if (!digit(p_)) {
          LexErrorHere(start, p_ < end_ ? p_ : end_,
                       "invalid number; expected digit after exponent sign");
        }
      } else if (!digit(p_)) {
        LexErrorHere(start, p_ < end_ ? p_ : end_,
                     "invalid number; expected '+', '-', or digit after exponent");
      }
      while (digit(p_)) ++p_;
    }
    return is_float;
  }

  void ReadNumber(std::uint32_t parent) {
    const char* start = p_;
    const bool is_float = ScanNumber();
    const char* stop = p_;
    if (!is_float) {
      if (*start == '-') {
        std::int64_t v = 0;
        const auto r = std::from_chars(start, stop, v);
        if (r.ec == std::errc() && r.ptr == stop) {
          Push(Kind::kInteger, parent);
          doc_->nodes_.back().bits = std::bit_cast<std::uint64_t>(v);
          return;
        }
      } else {
        std::uint64_t v = 0;
        const auto r = std::from_chars(start, stop, v);
        if (r.ec == std::errc() && r.ptr == stop) {
          Push(Kind::kUnsigned, parent);
          doc_->nodes_.back().bits = v;
          return;
        }
      }
      // Beyond 64 bits: a double, as nlohmann reads it.
    }
    const std::string_view token(start, static_cast<std::size_t>(stop - start));
    double d = 0;
    const auto r = std::from_chars(start, stop, d);
    if (r.ec == std::errc::result_out_of_range && !Overflows(token)) {
      d = *start == '-' ? -0.0 : 0.0;  // below the smallest subnormal: zero, as strtod gives
    } else if (r.ec != std::errc()) {
      d = std::numeric_limits<double>::infinity();
    }
    if (!std::isfinite(d)) {
      Throw(start, "number overflow parsing '" +
                       Quote(std::string_view(start, static_cast<std::size_t>(stop - start))) +
                       "' (beyond the range of a double)");
    }
    Push(Kind::kFloat, parent);
    doc_->nodes_.back().bits = std::bit_cast<std::uint64_t>(d);
  }

  // ---- duplicate keys ----

  // Key nodes hashed by (object, key bytes), for objects with more than kLinearKeyScan members.
  struct KeyHash {
    const Document* doc;
    std::size_t operator()(std::uint32_t key) const {
      return std::hash<std::string_view>()(KeyOf(doc->nodes_, doc->strings_, key)) ^
             (std::size_t{doc->nodes_[key].parent} * 0x9E3779B97F4A7C15ull);
    }
  };
  struct KeyEqual {
    const Document* doc;
    bool operator()(std::uint32_t a, std::uint32_t b) const {
      return doc->nodes_[a].parent == doc->nodes_[b].parent &&
             KeyOf(doc->nodes_, doc->strings_, a) == KeyOf(doc->nodes_, doc->strings_, b);
    }
  };

  void CheckDuplicate(std::uint32_t object, std::uint32_t key) {
    const std::vector<Node>& nodes = doc_->nodes_;
    const std::uint32_t members = nodes[object].size;  // complete members before this key
    const std::string_view name = KeyOf(nodes, doc_->strings_, key);
    bool duplicate = false;
    if (members < kLinearKeyScan) {
      for (std::uint32_t c = object + 1; c != key; c = SubtreeEnd(nodes, c + 1)) {
        duplicate = duplicate || SameKey(KeyOf(nodes, doc_->strings_, c), name);
      }
    } else {
      if (!large_keys_) {
        large_keys_.emplace(64, KeyHash{doc_}, KeyEqual{doc_});
      }
      if (members == kLinearKeyScan) {  // the object just became large: hash its earlier keys
        for (std::uint32_t c = object + 1; c != key; c = SubtreeEnd(nodes, c + 1)) {
          large_keys_->insert(c);
        }
      }
      duplicate = !large_keys_->insert(key).second;
    }
    if (duplicate) {
      throw InputError(source_, 0, 0,
                       PathOf(nodes, doc_->strings_, object, name) + ": duplicate key");
    }
  }

  std::string_view text_;
  const char* p_;
  const char* end_;
  Document* doc_;
  const std::string& source_;
  // Where a lexing error is reported from: the parser's state for nlohmann's wording.
  std::string_view lex_context_ = "value";
  std::string_view lex_expected_;
  bool lex_with_expected_ = false;
  std::optional<std::unordered_set<std::uint32_t, KeyHash, KeyEqual>> large_keys_;
};

Document ParseJsonText(std::string_view text, const std::string& source) {
  Document doc;
  Parser(text, source, &doc).Run();
  return doc;
}

std::string NumberText(double d) { return nlohmann::json(d).dump(); }

// ---- Value ----

bool Value::is_boolean() const { return kind() == Kind::kTrue || kind() == Kind::kFalse; }

bool Value::is_number() const {
  return kind() == Kind::kInteger || kind() == Kind::kUnsigned || kind() == Kind::kFloat;
}

bool Value::is_integer() const { return kind() == Kind::kInteger || kind() == Kind::kUnsigned; }

std::size_t Value::size() const { return is_array() || is_object() ? node().size : 0; }

std::string Value::path() const { return PathOf(doc_->nodes_, doc_->strings_, index_); }

double Value::NumberValue() const {
  const Node& n = node();
  switch (n.kind) {
    case Kind::kInteger:
      return static_cast<double>(std::bit_cast<std::int64_t>(n.bits));
    case Kind::kUnsigned:
      return static_cast<double>(n.bits);
    default:
      return std::bit_cast<double>(n.bits);
  }
}

std::string_view Value::StringValue() const {
  return std::string_view(doc_->strings_).substr(node().end, node().size);
}

std::string Value::Describe() const {
  const Node& n = node();
  switch (n.kind) {
    case Kind::kNull:
      return "null";
    case Kind::kFalse:
      return "false";
    case Kind::kTrue:
      return "true";
    case Kind::kInteger:
      return std::to_string(std::bit_cast<std::int64_t>(n.bits));
    case Kind::kUnsigned:
      return std::to_string(n.bits);
    case Kind::kFloat:
      return NumberText(std::bit_cast<double>(n.bits));
    case Kind::kString:
    case Kind::kKey: {
      std::string s(StringValue());
      if (s.size() > 40) {
        std::size_t cut = 37;  // not inside a UTF-8 sequence (continuation bytes are 10xxxxxx)
        while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
        s = s.substr(0, cut) + "...";
      }
      return "string " + nlohmann::json(s).dump();  // the reader admits only valid UTF-8
    }
    case Kind::kArray:
      return "an array of " + std::to_string(n.size);
    case Kind::kObject:
      return "an object";
  }
  return "an unsupported value";
}

nlohmann::json Value::ToNlohmann() const {
  const Node& n = node();
  switch (n.kind) {
    case Kind::kNull:
      return nullptr;
    case Kind::kFalse:
      return false;
    case Kind::kTrue:
      return true;
    case Kind::kInteger:
      return std::bit_cast<std::int64_t>(n.bits);
    case Kind::kUnsigned:
      return n.bits;
    case Kind::kFloat:
      return std::bit_cast<double>(n.bits);
    case Kind::kString:
    case Kind::kKey:
      return std::string(StringValue());
    case Kind::kArray: {
      nlohmann::json out = nlohmann::json::array();
      for (std::uint32_t c = index_ + 1; c != n.end; c = SubtreeEnd(doc_->nodes_, c)) {
        out.push_back(Value(doc_, c).ToNlohmann());
      }
      return out;
    }
    case Kind::kObject: {
      nlohmann::json out = nlohmann::json::object();
      for (std::uint32_t c = index_ + 1; c != n.end; c = SubtreeEnd(doc_->nodes_, c + 1)) {
        out[std::string(KeyOf(doc_->nodes_, doc_->strings_, c))] = Value(doc_, c + 1).ToNlohmann();
      }
      return out;
    }
  }
  return nullptr;
}

std::optional<Value> Value::Member(std::string_view key) const {
  const std::vector<Node>& nodes = doc_->nodes_;
  for (std::uint32_t c = index_ + 1; c != nodes[index_].end; c = SubtreeEnd(nodes, c + 1)) {
    if (SameKey(KeyOf(nodes, doc_->strings_, c), key)) return Value(doc_, c + 1);
  }
  return std::nullopt;
}

// ---- Schema reader ----

namespace {

std::string JoinNames(std::span<const std::string_view> names) {
  std::string s;
  for (std::string_view n : names) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

}  // namespace

std::string Type::Expected() const {
  switch (kind) {
    case Kind::kNumbers:
      return std::to_string(count) + " numbers";
    case Kind::kOneOf:
      return "one of " + JoinNames(names);
    default:
      return std::string(expected);
  }
}

void Value::Fail(std::string_view message) const {
  const std::string p = path();
  throw InputError(source(), 0, 0,
                   p.empty() ? std::string(message) : p + ": " + std::string(message));
}

void Value::FailMember(std::string_view key, std::string_view message) const {
  throw InputError(source(), 0, 0,
                   PathOf(doc_->nodes_, doc_->strings_, index_, key) + ": " + std::string(message));
}

void Value::FailExpected(std::string_view expected) const {
  Fail("expected " + std::string(expected) + ", found " + Describe());
}

void Value::Check(const Type& t) const {
  switch (t.kind) {
    case Type::Kind::kAny:
      return;
    case Type::Kind::kObject:
      if (!is_object()) {
        // The top level's own words, whatever the object is called inside the file.
        FailExpected(index_ == 0 ? std::string_view("a JSON object at the top level") : t.expected);
      }
      return;
    case Type::Kind::kArray:
      if (!is_array()) FailExpected(t.expected);
      return;
    case Type::Kind::kString:
      if (!is_string()) FailExpected(t.expected);
      return;
    case Type::Kind::kNumber: {
      if (!is_number()) FailExpected(t.expected);
      const double d = NumberValue();
      if (!std::isfinite(d)) FailExpected("a finite number");  // JSON text has none: defensive
      if (std::abs(d) > t.bound.max) {
        FailExpected("a number of magnitude at most " + std::string(t.bound.text));
      }
      return;
    }
    case Type::Kind::kInteger: {
      bool ok = false;
      if (kind() == Kind::kUnsigned) {
        const std::uint64_t u = node().bits;
        ok = u <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) &&
             static_cast<std::int64_t>(u) >= t.min && static_cast<std::int64_t>(u) <= t.max;
      } else if (kind() == Kind::kInteger) {
        const auto i = std::bit_cast<std::int64_t>(node().bits);
        ok = i >= t.min && i <= t.max;
      }
      if (!ok) FailExpected(t.expected);
      return;
    }
    case Type::Kind::kNumbers: {
      const std::string expected = t.Expected();
      if (!is_array()) FailExpected(expected);
      if (node().size != static_cast<std::uint32_t>(t.count)) {
        Fail("expected " + expected + ", found " + std::to_string(node().size));
      }
      const Type element = type::Number(t.bound);
      for (std::uint32_t c = index_ + 1; c != node().end; c = SubtreeEnd(doc_->nodes_, c)) {
        Value(doc_, c).Check(element);
      }
      return;
    }
    case Type::Kind::kOneOf:
      if (is_string()) {
        for (std::string_view n : t.names) {
          if (n == StringValue()) return;
        }
      }
      FailExpected(t.Expected());
  }
}

Object Value::AsObject(std::span<const Key> keys, const Type& object_type) const {
  MWARP_ASSERT(object_type.kind == Type::Kind::kObject, "AsObject needs an object type");
  MWARP_ASSERT(keys.size() <= Object::kMaxKeys, "more keys than Object::kMaxKeys");
  Check(object_type);
  Object object(*this, keys);
  const std::vector<Node>& nodes = doc_->nodes_;
  for (std::uint32_t c = index_ + 1; c != node().end; c = SubtreeEnd(nodes, c + 1)) {
    const std::string_view key = KeyOf(nodes, doc_->strings_, c);
    std::size_t i = 0;
    while (i < keys.size() && !SameKey(keys[i].name, key)) ++i;
    if (i == keys.size()) {
      std::string names;
      for (const Key& k : keys) {
        if (!names.empty()) names += ", ";
        names += k.name;
      }
      Value(doc_, c + 1).Fail("unknown key; expected one of " + names);
    }
    object.members_[i] = c + 1;  // keys are unique (the parser rejects duplicates)
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (object.members_[i] != Object::kAbsent) {
      Value(doc_, object.members_[i]).Check(keys[i].type);
    } else if (keys[i].presence == kRequired) {
      FailMember(keys[i].name, "missing; expected " + keys[i].type.Expected());
    }
  }
  return object;
}

std::vector<std::pair<std::string_view, Value>> Value::AsMap(const Type& object_type) const {
  MWARP_ASSERT(object_type.kind == Type::Kind::kObject, "AsMap needs an object type");
  Check(object_type);
  std::vector<std::pair<std::string_view, Value>> members;
  members.reserve(node().size);
  for (std::uint32_t c = index_ + 1; c != node().end; c = SubtreeEnd(doc_->nodes_, c + 1)) {
    members.emplace_back(KeyOf(doc_->nodes_, doc_->strings_, c), Value(doc_, c + 1));
  }
  return members;
}

Value::Elements Value::AsArray(const Type& array_type) const {
  MWARP_ASSERT(array_type.kind == Type::Kind::kArray, "AsArray needs an array type");
  Check(array_type);
  return Elements(doc_, index_);
}

Value::Elements::Iterator& Value::Elements::Iterator::operator++() {
  index_ = SubtreeEnd(doc_->nodes_, index_);
  return *this;
}

double Value::AsNumber(const Type& t) const {
  MWARP_ASSERT(t.kind == Type::Kind::kNumber, "AsNumber needs a number type");
  Check(t);
  return NumberValue();
}

std::int64_t Value::IntegerValue() const {
  return kind() == Kind::kUnsigned ? static_cast<std::int64_t>(node().bits)
                                   : std::bit_cast<std::int64_t>(node().bits);
}

std::int64_t Value::AsInteger(const Type& t) const {
  MWARP_ASSERT(t.kind == Type::Kind::kInteger, "AsInteger needs an integer type");
  Check(t);
  return IntegerValue();
}

std::string Value::AsString(const Type& t) const {
  MWARP_ASSERT(t.kind == Type::Kind::kString, "AsString needs a string type");
  Check(t);
  return std::string(StringValue());
}

std::size_t Value::OneOfIndex(const Type& t) const {
  std::size_t i = 0;
  while (t.names[i] != StringValue()) ++i;
  return i;
}

std::size_t Value::AsOneOf(const Type& t) const {
  MWARP_ASSERT(t.kind == Type::Kind::kOneOf, "AsOneOf needs a one-of type");
  Check(t);
  return OneOfIndex(t);
}

void Value::NumbersValues(double* out) const {
  std::size_t i = 0;
  for (std::uint32_t c = index_ + 1; c != node().end; c = SubtreeEnd(doc_->nodes_, c)) {
    out[i++] = Value(doc_, c).NumberValue();
  }
}

void Value::NumbersInto(const Type& t, double* out, int n) const {
  MWARP_ASSERT(t.kind == Type::Kind::kNumbers && t.count == n, "AsNumbers<N> needs Numbers(N)");
  Check(t);
  NumbersValues(out);
}

// ---- Object ----

std::size_t Object::Declared(std::string_view key) const {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (SameKey(keys_[i].name, key)) return i;
  }
  MWARP_ASSERT(false, "a key the object does not declare");
  std::abort();
}

bool Object::Has(std::string_view key) const { return members_[Declared(key)] != kAbsent; }

std::optional<Value> Object::Find(std::string_view key) const {
  const std::uint32_t m = members_[Declared(key)];  // checked by AsObject
  if (m == kAbsent) return std::nullopt;
  return Value(value_.doc_, m);
}

Value Object::Present(std::string_view key) const {
  const std::size_t i = Declared(key);
  if (members_[i] == kAbsent) {
    value_.FailMember(key, "missing; expected " + keys_[i].type.Expected());
  }
  return Value(value_.doc_, members_[i]);
}

Value Object::Get(std::string_view key) const { return Present(key); }  // checked by AsObject

// The typed reads: AsObject checked the types.
std::int64_t Object::Integer(std::string_view key) const {
  MWARP_ASSERT(TypeOf(key).kind == Type::Kind::kInteger, "Integer() of a key not declared so");
  return Present(key).IntegerValue();
}

double Object::Number(std::string_view key) const {
  MWARP_ASSERT(TypeOf(key).kind == Type::Kind::kNumber, "Number() of a key not declared so");
  return Present(key).NumberValue();
}

std::string Object::String(std::string_view key) const {
  MWARP_ASSERT(TypeOf(key).kind == Type::Kind::kString, "String() of a key not declared so");
  return std::string(Present(key).StringValue());
}

std::size_t Object::OneOf(std::string_view key) const {
  MWARP_ASSERT(TypeOf(key).kind == Type::Kind::kOneOf, "OneOf() of a key not declared so");
  return Present(key).OneOfIndex(TypeOf(key));
}

int Object::ExactlyOneOf(std::string_view a, std::string_view b) const {
  const bool has_a = Has(a);
  const bool has_b = Has(b);
  if (has_a == has_b) {
    Fail("expected exactly one of " + std::string(a) + " and " + std::string(b) + ", found " +
         (has_a ? "both" : "neither"));
  }
  return has_a ? 0 : 1;
}

}  // namespace mwarp::json_text
