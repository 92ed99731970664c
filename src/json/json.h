// JSON input files of the project (constraint files, roles files, joint limits): a strict reader
// whose errors carry line and column, and a schema reader that gives all three files the same
// JSON-path messages. Nothing here opens files: callers read the bytes (io::ReadWholeFile) and
// pass them in. Output JSON (reports, `mwarp info --json`) is written with nlohmann::json.
//
// Reader (ParseJsonText): a hand-written, iterative, single-pass parser of strict RFC 8259 text
// into a Document (all values in one array in document order, strings in one buffer).
// - Accepted: exactly one value, with white space (space, tab, LF, CR) around it; one leading
//   UTF-8 byte order mark (EF BB BF) is skipped, a partial one is an error.
// - Rejected with a position: comments, trailing commas, single quotes, NaN/Infinity, leading
//   zeros and "+1", unescaped control characters (U+0000..U+001F) in strings, ill-formed UTF-8
//   (overlong forms, surrogates, beyond U+10FFFF, truncated sequences), bad escapes, unpaired
//   surrogate escapes, any byte after the value (a NUL byte included), a number beyond the range
//   of a double, nesting deeper than kMaxDepth.
// - A key twice in one object is an error naming its JSON path: "constraints[1].frame: duplicate
//   key" (line 0: the path names the place).
// - Numbers: as nlohmann reads them (a test compares the two): an integer literal (no fraction or
//   exponent) is a signed or unsigned 64-bit integer, or a double when it does not fit; anything
//   else is the nearest double. Numbers that underflow become 0 or subnormal.
// - Messages follow nlohmann's wording, which the project's tests pin: "syntax error while parsing
//   <value|object key|object separator|array|object> - unexpected ']'; expected '[', '{', or a
//   literal", "... - invalid literal; last read: 'tru}'", "... - invalid string: ill-formed UTF-8
//   byte; last read: '"ab\xC3('", "number overflow parsing '1e400' (beyond the range of a
//   double)". Quoted input is valid UTF-8 (other bytes are written \xNN, control characters
//   <U+001F>) and at most 40 bytes long.
// - Positions: line and column are 1-based and count bytes (a BOM counts as 3 columns; "\r\n"
//   ends a line at its "\n"); they name the first byte of an unexpected token, the offending byte
//   inside a malformed one, the first byte of a number that overflows, and the byte after the
//   last one at the end of the input.
// - Cost: time linear in the size of the text (every byte is looked at a bounded number of times;
//   duplicate keys are found with a hash set once an object has more than 8 keys); memory 24 bytes
//   per value and per key, plus the decoded strings. Texts of 4 GiB or more are refused.
//
// Schema reader (Value, Object, Key, Type). A reader declares what each object may hold (keys,
// types, ranges, required or optional; Value::AsObject checks them all) and reads typed values;
// every mistake throws InputError(source, 0, 0, "<path>: <message>") in one wording:
//   "<path>: expected <what>, found <Describe()>"        wrong type or value
//   "<path>: expected N numbers, found M"                an array of numbers of the wrong length
//   "<path>: missing; expected <what>"                   a required key is absent
//   "<key path>: unknown key; expected one of a, b, c"   a key the object does not declare
//   "<path>: expected exactly one of a and b, found both|neither"
// Paths: "version", "constraints[3].position[0]", "skeleton.roles.chest"; the top level has the
// empty path, so its messages have no "<path>: " and its type error reads "expected a JSON object
// at the top level, found ...". <what> is Type::Expected(): "an integer >= 0", "one of left_hand,
// right_hand", "3 numbers", "a number". Members are visited in file order.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.h"

namespace mwarp::json_text {

// Deepest nesting of arrays and objects ParseJsonText accepts (the top-level value is level 1).
// The project's files need 5 (constraints[i].orientation.quaternion); the bound keeps anything
// that walks a value recursively (ToNlohmann, nlohmann's dump) far from the end of the stack.
inline constexpr int kMaxDepth = 256;

namespace detail {
// One value of a Document. Containers store their size and the index after their last descendant;
// an object's members are (key node, value) pairs.
struct Node {
  enum class Kind : std::uint8_t {
    kNull,
    kFalse,
    kTrue,
    kInteger,   // bits: std::int64_t
    kUnsigned,  // bits: std::uint64_t (non-negative literals)
    kFloat,     // bits: double
    kString,    // size bytes at offset `end` of Document::strings_
    kKey,       // as kString; the key of the member that follows
    kArray,
    kObject,
  };
  Kind kind = Kind::kNull;
  std::uint32_t parent = 0;  // index of the enclosing array or object; the root: kNoParent
  std::uint32_t size = 0;    // arrays: elements; objects: members; strings and keys: bytes
  std::uint32_t end = 0;     // containers: index after the last descendant; strings: offset
  std::uint64_t bits = 0;    // numbers
  static constexpr std::uint32_t kNoParent = 0xFFFFFFFF;
};
}  // namespace detail

// A parsed JSON text: its values and the name of its source (for messages).
class Document {
 public:
  const std::string& source() const { return source_; }

 private:
  friend class Value;
  friend class Parser;
  friend class Object;
  std::string source_;
  std::vector<detail::Node> nodes_;  // document order; nodes_[0] is the top level
  std::string strings_;              // decoded strings and keys, back to back
};

// Parses `text` read from `source`. Broken JSON throws InputError(source, line, column,
// "invalid JSON: ...") where line and column locate the offending byte and the message says what
// was expected and what was found; a duplicate key throws InputError(source, 0, 0, "<path>:
// duplicate key").
Document ParseJsonText(std::string_view text, const std::string& source);

// The shortest text that reads back as `d`, as JSON writers print it: "0.0", "2.5", "1e-12",
// "1e+308", "9.999999999999999e+22".
std::string NumberText(double d);

// ---- Schema reader ----

// The largest magnitude a number may have, and how messages write it: {1e12, "1e12"} gives
// "expected a number of magnitude at most 1e12, found 1e+308". The default bounds nothing.
struct Bound {
  double max = std::numeric_limits<double>::infinity();
  std::string_view text;
};

// What a value must be. Build with the functions of namespace `type` below.
struct Type {
  enum class Kind { kAny, kObject, kArray, kString, kNumber, kInteger, kNumbers, kOneOf };
  Kind kind = Kind::kAny;
  std::string_view expected;                // the words after "expected" (kAny ... kInteger)
  std::int64_t min = 0, max = 0;            // kInteger: inclusive range
  int count = 0;                            // kNumbers: length of the array
  Bound bound;                              // kNumber, kNumbers: largest magnitude
  std::span<const std::string_view> names;  // kOneOf: the strings allowed, in message order

  // "an integer >= 0", "3 numbers", "one of a, b, c", "a number", ...
  std::string Expected() const;
};

namespace type {
// Anything (documentation keys such as "note").
constexpr Type Any() {
  Type t;
  t.expected = "anything";
  return t;
}
// An object: "expected an object, found ..." (or the given words).
constexpr Type Object(std::string_view expected = "an object") {
  Type t;
  t.kind = Type::Kind::kObject;
  t.expected = expected;
  return t;
}
constexpr Type Array(std::string_view expected = "an array") {
  Type t;
  t.kind = Type::Kind::kArray;
  t.expected = expected;
  return t;
}
constexpr Type String(std::string_view expected = "a string") {
  Type t;
  t.kind = Type::Kind::kString;
  t.expected = expected;
  return t;
}
// A number (integer or not) of magnitude at most bound.max.
constexpr Type Number(Bound bound = {}) {
  Type t;
  t.kind = Type::Kind::kNumber;
  t.expected = "a number";
  t.bound = bound;
  return t;
}
// A JSON integer literal (no fraction or exponent) in [min, max]; `expected` says so in words
// ("an integer >= 0", "1").
constexpr Type Integer(std::int64_t min, std::int64_t max, std::string_view expected) {
  Type t;
  t.kind = Type::Kind::kInteger;
  t.expected = expected;
  t.min = min;
  t.max = max;
  return t;
}
// An array of exactly `count` numbers, each of magnitude at most bound.max.
constexpr Type Numbers(int count, Bound bound = {}) {
  Type t;
  t.kind = Type::Kind::kNumbers;
  t.count = count;
  t.bound = bound;
  return t;
}
// One of the strings `names` (which must outlive the Type).
constexpr Type OneOf(std::span<const std::string_view> names) {
  Type t;
  t.kind = Type::Kind::kOneOf;
  t.names = names;
  return t;
}
}  // namespace type

enum class Presence { kRequired, kOptional };
inline constexpr Presence kRequired = Presence::kRequired;
inline constexpr Presence kOptional = Presence::kOptional;

// One key an object may hold.
struct Key {
  std::string_view name;
  Presence presence = kOptional;
  Type type;
};

class Object;

// A value of a Document: a handle (the document must outlive it) that knows its JSON path.
class Value {
 public:
  // The top level of `document`.
  explicit Value(const Document& document) : doc_(&document), index_(0) {}

  const std::string& source() const { return doc_->source_; }
  // "constraints[3].position" ("" for the top level). Computed on demand.
  std::string path() const;

  bool is_null() const { return kind() == detail::Node::Kind::kNull; }
  bool is_boolean() const;
  bool is_number() const;
  bool is_integer() const;  // an integer literal that fits 64 bits (signed or unsigned)
  bool is_string() const { return kind() == detail::Node::Kind::kString; }
  bool is_array() const { return kind() == detail::Node::Kind::kArray; }
  bool is_object() const { return kind() == detail::Node::Kind::kObject; }
  // Arrays: elements; objects: members; else 0.
  std::size_t size() const;

  // "3", "2.5", "1e+308", "string \"abc\"", "an array of 2", "an object", "true", "null": what
  // the value is, for "expected X, found Y" messages. Strings longer than 40 bytes are shortened
  // at a UTF-8 character boundary.
  std::string Describe() const;
  // The value as an nlohmann::json (tests, fuzzing).
  nlohmann::json ToNlohmann() const;

  // Throws InputError(source, 0, 0, "<path>: <message>") ("<message>" at the top level).
  [[noreturn]] void Fail(std::string_view message) const;
  // Fail("expected <expected>, found <Describe()>").
  [[noreturn]] void FailExpected(std::string_view expected) const;

  // Throws the type's message unless the value is of `type` (for kNumbers also each element).
  void Check(const Type& type) const;

  // The value as an object with these keys (at most Object::kMaxKeys), checked in this order: it is
  // an object
  // (`object_type`, whose words replace "an object"); it has no key outside `keys` (the first such
  // key in file order is named); then each key in declaration order is present when required and
  // of its declared type when present (for objects and arrays: the container, not what it holds).
  // Rules between keys are the caller's, after this. `keys` must outlive the Object.
  Object AsObject(std::span<const Key> keys, const Type& object_type = type::Object()) const;
  // An object whose keys are data (a map, such as the role table): its members in file order.
  std::vector<std::pair<std::string_view, Value>> AsMap(const Type& object_type) const;
  // An array's elements, visited in order (a range: for (Value e : v.AsArray()) ...).
  class Elements;
  Elements AsArray(const Type& array_type = type::Array()) const;
  double AsNumber(const Type& t = type::Number()) const;
  std::int64_t AsInteger(const Type& t) const;
  std::string AsString(const Type& t = type::String()) const;
  // kOneOf: the index of the value in t.names.
  std::size_t AsOneOf(const Type& t) const;
  // kNumbers with t.count == N.
  template <int N>
  std::array<double, static_cast<std::size_t>(N)> AsNumbers(const Type& t) const {
    std::array<double, static_cast<std::size_t>(N)> out{};
    NumbersInto(t, out.data(), N);
    return out;
  }

 private:
  friend class Object;
  Value(const Document* doc, std::uint32_t index) : doc_(doc), index_(index) {}
  const detail::Node& node() const { return doc_->nodes_[index_]; }
  detail::Node::Kind kind() const { return node().kind; }
  // The value of a number / integer / string / array of numbers, unchecked (the caller checked
  // the type).
  double NumberValue() const;
  std::int64_t IntegerValue() const;
  std::string_view StringValue() const;
  void NumbersValues(double* out) const;
  // The member `key` of an object; nullopt when absent.
  std::optional<Value> Member(std::string_view key) const;
  void NumbersInto(const Type& t, double* out, int n) const;
  // kOneOf, unchecked: the index of the value in t.names.
  std::size_t OneOfIndex(const Type& t) const;
  // Fail() at the path of this object's (absent) member `key`.
  [[noreturn]] void FailMember(std::string_view key, std::string_view message) const;

  const Document* doc_;
  std::uint32_t index_;
};

// The elements of an array (Value::AsArray): a forward range of Values.
class Value::Elements {
 public:
  class Iterator {
   public:
    Value operator*() const { return Value(doc_, index_); }
    Iterator& operator++();
    bool operator!=(const Iterator& other) const { return index_ != other.index_; }

   private:
    friend class Elements;
    Iterator(const Document* doc, std::uint32_t index) : doc_(doc), index_(index) {}
    const Document* doc_;
    std::uint32_t index_;
  };
  Iterator begin() const { return Iterator(doc_, array_ + 1); }
  Iterator end() const { return Iterator(doc_, doc_->nodes_[array_].end); }
  std::size_t size() const { return doc_->nodes_[array_].size; }

 private:
  friend class Value;
  Elements(const Document* doc, std::uint32_t array) : doc_(doc), array_(array) {}
  const Document* doc_;
  std::uint32_t array_;
};

// An object read against its declared keys (Value::AsObject).
class Object {
 public:
  const Value& value() const { return value_; }
  std::string path() const { return value_.path(); }
  [[noreturn]] void Fail(std::string_view message) const { value_.Fail(message); }
  // Throws InputError(source, 0, 0, "<path>.<key>: <message>") for a declared key, present or not
  // (rules between keys: "order: missing" only beside euler_deg).
  [[noreturn]] void FailAt(std::string_view key, std::string_view message) const {
    Declared(key);
    value_.FailMember(key, message);
  }

  // Whether the object holds `key` (which must be declared).
  bool Has(std::string_view key) const;
  // The member `key` (of its declared type); nullopt when absent.
  std::optional<Value> Find(std::string_view key) const;
  // The member `key` (of its declared type). Absent: "<key path>: missing; expected <type>"
  // (required keys are known to be present).
  Value Get(std::string_view key) const;

  // Typed reads of declared keys, present or "missing" as Get (the declared type must be of that
  // kind).
  std::int64_t Integer(std::string_view key) const;
  double Number(std::string_view key) const;
  std::string String(std::string_view key) const;
  std::size_t OneOf(std::string_view key) const;
  template <int N>
  std::array<double, static_cast<std::size_t>(N)> Numbers(std::string_view key) const {
    MWARP_ASSERT(TypeOf(key).kind == Type::Kind::kNumbers && TypeOf(key).count == N,
                 "Numbers<N> of a key not declared Numbers(N)");
    std::array<double, static_cast<std::size_t>(N)> out{};
    Present(key).NumbersValues(out.data());
    return out;
  }

  // Exactly one of keys `a` and `b` is present: returns 0 for a, 1 for b; else fails with
  // "expected exactly one of a and b, found both" (or "neither").
  int ExactlyOneOf(std::string_view a, std::string_view b) const;

  static constexpr std::size_t kMaxKeys = 32;

 private:
  friend class Value;
  static constexpr std::uint32_t kAbsent = 0xFFFFFFFF;
  Object(Value value, std::span<const Key> keys) : value_(value), keys_(keys) {
    members_.fill(kAbsent);
  }
  // Index of `key` in keys_ (which must declare it), and its type.
  std::size_t Declared(std::string_view key) const;
  const Type& TypeOf(std::string_view key) const { return keys_[Declared(key)].type; }
  // The member `key`, unchecked; absent: "missing; expected <type>".
  Value Present(std::string_view key) const;

  Value value_;
  std::span<const Key> keys_;
  std::array<std::uint32_t, kMaxKeys> members_;  // per declared key: its value's node, or kAbsent
};

}  // namespace mwarp::json_text
