// The JSON reader (ParseJsonText) and the schema reader (Value, Object) of json/json.h.
//
// Truth: nlohmann::json::parse, an independent implementation, decides what valid JSON means and
// what its values are (every accepted text must give the same value, every text nlohmann rejects
// must be rejected); positions and messages are counted and written by hand from the texts below.
#include "json/json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"

namespace mwarp::json_text {
namespace {

using nlohmann::json;
using namespace std::literals;

json Parsed(std::string_view text) {
  const Document doc = ParseJsonText(text, "t.json");
  return Value(doc).ToNlohmann();
}

// The error ParseJsonText throws for `text` (fails the test when it accepts it).
InputError ErrorOf(std::string_view text) {
  try {
    ParseJsonText(text, "t.json");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text;
  return InputError("", 0, 0, "");
}

bool NlohmannAccepts(std::string_view text) {
  return json::accept(text.begin(), text.end(), /*ignore_comments=*/false);
}

// Same value, same number kinds (nlohmann's == compares 1 and 1.0 equal; dump does not).
void ExpectSameAsNlohmann(std::string_view text) {
  SCOPED_TRACE(std::string(text));
  const json truth = json::parse(text);
  const json ours = Parsed(text);
  EXPECT_EQ(ours, truth);
  EXPECT_EQ(ours.dump(), truth.dump());
}

TEST(JsonReader, ValidTextsReadAsNlohmannReadsThem) {
  const char* texts[] = {
      "0",
      "-0",
      "1",
      "-1",
      "2.5",
      "-0.0",
      "1e3",
      "1E+3",
      "1e-3",
      "0.1e1",
      "9223372036854775807",   // largest int64
      "-9223372036854775808",  // smallest int64
      "18446744073709551615",  // largest uint64
      "18446744073709551616",  // beyond: a double
      "-9223372036854775809",  // beyond: a double
      "99999999999999999999999",
      "1.7976931348623157e308",   // DBL_MAX
      "4.9406564584124654e-324",  // the smallest subnormal
      "2.2250738585072011e-308",  // a subnormal next to DBL_MIN
      "1e-400",
      "-1e-400",  // underflow: zero of the sign
      "0.30000000000000004",
      "123456789012345678901234567890e-10",
      "true",
      "false",
      "null",
      "\"\"",
      "\"abc\"",
      R"("\"\\\/\b\f\n\r\t")",
      R"("\u0041\u00e9\u20AC\uD83D\uDE00\u0000")",
      "\"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\xEF\xBF\xBF\xF4\x8F\xBF\xBF\x7F\"",
      "[]",
      "{}",
      "[[]]",
      "[{}]",
      "{\"a\":[]}",
      " \t\r\n[ 1 , 2 ]\n ",
      R"({"b": 1, "a": {"c": [1, 2.5, "x", null, true, false, {}, []]}, "": 0})",
      "\xEF\xBB\xBF{\"bom\": 1}",
      R"({"a": 1, "b": 2, "c": 3, "d": 4, "e": 5, "f": 6, "g": 7, "h": 8, "i": 9, "j": 10})",
  };
  for (const char* text : texts) ExpectSameAsNlohmann(text);
}

// Random documents (seeded) written by nlohmann in several layouts read back equal.
json RandomValue(std::mt19937_64& rng, int depth) {
  std::uniform_int_distribution<int> kind(0, depth > 4 ? 5 : 7);
  switch (kind(rng)) {
    case 0:
      return nullptr;
    case 1:
      return rng() % 2 == 0;
    case 2:
      return static_cast<std::int64_t>(rng());
    case 3:
      return rng();
    case 4: {
      const double d = std::ldexp(static_cast<double>(rng() % 1000000) - 500000.0,
                                  static_cast<int>(rng() % 200) - 100);
      return d;
    }
    case 5: {
      std::string s;
      const int n = static_cast<int>(rng() % 12);
      for (int i = 0; i < n; ++i) {
        const char* pieces[] = {"a", "\"", "\\", "\n", "\x01", "\xC3\xA9", "\xF0\x9F\x98\x80", " "};
        s += pieces[rng() % 8];
      }
      return s;
    }
    case 6: {
      json a = json::array();
      const int n = static_cast<int>(rng() % 5);
      for (int i = 0; i < n; ++i) a.push_back(RandomValue(rng, depth + 1));
      return a;
    }
    default: {
      json o = json::object();
      const int n = static_cast<int>(rng() % 12);  // beyond 8: the hash set's path
      for (int i = 0; i < n; ++i) o["k" + std::to_string(rng() % 20)] = RandomValue(rng, depth + 1);
      return o;
    }
  }
}

TEST(JsonReader, RandomDocumentsReadBackEqual) {
  const std::uint64_t seed = 20240611;
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 2000; ++i) {
    const json value = RandomValue(rng, 0);
    for (int indent : {-1, 0, 2}) {
      const std::string text = value.dump(indent);
      SCOPED_TRACE("seed " + std::to_string(seed) + ", document " + std::to_string(i) + ": " +
                   text);
      EXPECT_EQ(Parsed(text).dump(), value.dump());
    }
  }
}

struct BadText {
  std::string_view text;
  int line;
  int column;
  const char* message;  // after "invalid JSON: "
};

// Positions counted by hand: the first byte of an unexpected token, the offending byte of a
// malformed one, the byte after the end for a truncated text.
const BadText kBadTexts[] = {
    {"", 1, 1,
     "syntax error while parsing value - unexpected end of input; expected '[', '{', or a literal"},
    {"   ", 1, 4,
     "syntax error while parsing value - unexpected end of input; expected '[', '{', or a literal"},
    {"[1,]", 1, 4,
     "syntax error while parsing value - unexpected ']'; expected '[', '{', or a literal"},
    {"{\"a\": 1,}", 1, 9,
     "syntax error while parsing object key - unexpected '}'; expected string literal"},
    {"{\"a\" 1}", 1, 6,
     "syntax error while parsing object separator - unexpected number literal; expected ':'"},
    {"{1: 2}", 1, 2,
     "syntax error while parsing object key - unexpected number literal; expected string literal"},
    {"{'a': 1}", 1, 2,
     "syntax error while parsing object key - invalid literal; last read: '''; expected string "
     "literal"},
    {"[1 2]", 1, 4, "syntax error while parsing array - unexpected number literal; expected ']'"},
    {"{\"a\": 1 \"b\": 2}", 1, 9,
     "syntax error while parsing object - unexpected string literal; expected '}'"},
    {"[1] [2]", 1, 5, "syntax error while parsing value - unexpected '['; expected end of input"},
    {"[1] x", 1, 5,
     "syntax error while parsing value - invalid literal; last read: 'x'; expected end of input"},
    {"[1]\0"sv, 1, 4,
     "syntax error while parsing value - invalid literal; last read: '<U+0000>'; expected end of "
     "input"},
    {"{\"version\": 1, // v1\n}", 1, 16,
     "syntax error while parsing object key - invalid literal; last read: '/'; expected string "
     "literal"},
    {"[1, /* c */ 2]", 1, 5, "syntax error while parsing value - invalid literal; last read: '/'"},
    {"tru", 1, 4, "syntax error while parsing value - invalid literal; last read: 'tru'"},
    {"[tru}", 1, 5, "syntax error while parsing value - invalid literal; last read: 'tru}'"},
    {"[NaN]", 1, 2, "syntax error while parsing value - invalid literal; last read: 'N'"},
    {"[-Infinity]", 1, 3,
     "syntax error while parsing value - invalid number; expected digit after '-'; last read: "
     "'-I'"},
    {"[+1]", 1, 2, "syntax error while parsing value - invalid literal; last read: '+'"},
    {"[01]", 1, 3, "syntax error while parsing array - unexpected number literal; expected ']'"},
    {"[1.]", 1, 4,
     "syntax error while parsing value - invalid number; expected digit after '.'; last read: "
     "'1.]'"},
    {"[1e]", 1, 4,
     "syntax error while parsing value - invalid number; expected '+', '-', or digit after "
     "exponent; last read: '1e]'"},
    {"[1e+]", 1, 5,
     "syntax error while parsing value - invalid number; expected digit after exponent sign; last "
     "read: '1e+]'"},
    {"[.5]", 1, 2, "syntax error while parsing value - invalid literal; last read: '.'"},
    {"[1e400]", 1, 2, "number overflow parsing '1e400' (beyond the range of a double)"},
    {"[0, -123.5e9999]", 1, 5,
     "number overflow parsing '-123.5e9999' (beyond the range of a double)"},
    {"\"abc", 1, 5,
     "syntax error while parsing value - invalid string: missing closing quote; last read: "
     "'\"abc'"},
    {"\"a\nb\"", 1, 3,
     "syntax error while parsing value - invalid string: control character U+000A (LF) must be "
     "escaped to \\u000A or \\n; last read: '\"a<U+000A>'"},
    {"\"a\tb\"", 1, 3,
     "syntax error while parsing value - invalid string: control character U+0009 (HT) must be "
     "escaped to \\u0009 or \\t; last read: '\"a<U+0009>'"},
    {"\"\\x\"", 1, 3,
     "syntax error while parsing value - invalid string: forbidden character after backslash; last "
     "read: '\"\\x'"},
    {"\"\\u12G4\"", 1, 6,
     "syntax error while parsing value - invalid string: '\\u' must be followed by 4 hex digits; "
     "last read: '\"\\u12G'"},
    {"\"\\uDC00\"", 1, 7,
     "syntax error while parsing value - invalid string: surrogate U+DC00..U+DFFF must follow "
     "U+D800..U+DBFF; last read: '\"\\uDC00'"},
    {"\"\\uD800\"", 1, 8,
     "syntax error while parsing value - invalid string: surrogate U+D800..U+DBFF must be followed "
     "by U+DC00..U+DFFF; last read: '\"\\uD800\"'"},
    {"\"\\uD800\\u0041\"", 1, 13,
     "syntax error while parsing value - invalid string: surrogate U+D800..U+DBFF must be followed "
     "by U+DC00..U+DFFF; last read: '\"\\uD800\\u0041'"},
    {"{\"k\\q\": 1}", 1, 5,
     "syntax error while parsing object key - invalid string: forbidden character after backslash; "
     "last read: '\"k\\q'; expected string literal"},
    // Ill-formed UTF-8 (RFC 3629): the offending byte, quoted as \xNN.
    {"\"a\x80\"", 1, 3,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"a\\x80'"},
    {"\"\xC0\x80\"", 1, 2,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"\\xC0'"},
    {"\"\xC3(\"", 1, 3,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"\\xC3('"},
    {"\"\xE0\x80\x80\"", 1, 3,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"\\xE0\\x80'"},
    {"\"\xED\xA0\x80\"", 1, 3,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"\\xED\\xA0'"},
    {"\"\xF4\x90\x80\x80\"", 1, 3,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"\\xF4\\x90'"},
    {"\"\xF5\x80\x80\x80\"", 1, 2,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"\\xF5'"},
    {"\"\xE2\x82", 1, 4,
     "syntax error while parsing value - invalid string: ill-formed UTF-8 byte; last read: "
     "'\"\\xE2\\x82'"},
    {"[\xFF]", 1, 2, "syntax error while parsing value - invalid literal; last read: '\\xFF'"},
    // Byte order marks: only a complete one, only at the start.
    {"\xEF\xBB{}", 1, 3,
     "syntax error while parsing value - invalid BOM; must be 0xEF 0xBB 0xBF if given; last read: "
     "'\\xEF\\xBB{'"},
    {"\xEF", 1, 2,
     "syntax error while parsing value - invalid BOM; must be 0xEF 0xBB 0xBF if given; last read: "
     "'\\xEF'"},
    {"[\xEF\xBB\xBF]", 1, 2,
     "syntax error while parsing value - invalid literal; last read: '\\xEF'"},
    // Lines and columns: "\r\n" ends a line at "\n"; a BOM counts 3 columns.
    {"{\r\n  \"a\": [}", 2, 9,
     "syntax error while parsing value - unexpected '}'; expected '[', '{', or a literal"},
    {"\xEF\xBB\xBF[1,]", 1, 7,
     "syntax error while parsing value - unexpected ']'; expected '[', '{', or a literal"},
    {"[\n1,\n\n  2,\n", 5, 1,
     "syntax error while parsing value - unexpected end of input; expected '[', '{', or a literal"},
};

TEST(JsonReader, BrokenTextsGiveLineColumnAndWhatWasExpected) {
  for (const BadText& c : kBadTexts) {
    const std::string_view text = c.text;
    SCOPED_TRACE(std::string(text));
    const InputError e = ErrorOf(text);
    EXPECT_EQ(e.file(), "t.json");
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.column(), c.column) << e.what();
    EXPECT_EQ(e.message(), std::string("invalid JSON: ") + c.message);
    // Independent truth: nlohmann rejects every one of them (except a NUL after the value, which
    // it takes for the end of the input).
    if (text.find('\0') == std::string_view::npos) {
      EXPECT_FALSE(NlohmannAccepts(text));
    }
    // Messages are valid UTF-8 (nlohmann's dump throws on invalid UTF-8).
    EXPECT_NO_THROW(json(e.message()).dump());
  }
}

TEST(JsonReader, QuotesAtMost40BytesOfALongToken) {
  const std::string text = "\"" + std::string(100000, 'a') + "\x01\"";
  const InputError e = ErrorOf(text);
  EXPECT_EQ(e.column(), 100002);
  EXPECT_EQ(e.message(),
            "invalid JSON: syntax error while parsing value - invalid string: control character "
            "U+0001 (SOH) must be escaped to \\u0001; last read: '..." +
                std::string(39, 'a') + "<U+0001>'");
}

TEST(JsonReader, DuplicateKeysNameTheirJsonPath) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {R"({"a": 1, "a": 2})", "a: duplicate key"},
      {R"({"x": [0, {"b": 1, "c": 2, "b": 3}]})", "x[1].b: duplicate key"},
      {R"([[], [{"k": {"z": 1, "z": 1}}]])", "[1][0].k.z: duplicate key"},
      {R"({"constraints": [{"frame": 1}, {"frame": 2, "frame": 3}]})",
       "constraints[1].frame: duplicate key"},
      // Beyond 8 keys: found by the hash set, whether the first is early or late.
      {R"({"o": {"k1":1,"k2":2,"k3":3,"k4":4,"k5":5,"k6":6,"k7":7,"k8":8,"k9":9,"k1":0}})",
       "o.k1: duplicate key"},
      {R"({"o": {"k1":1,"k2":2,"k3":3,"k4":4,"k5":5,"k6":6,"k7":7,"k8":8,"k9":9,"k9":0}})",
       "o.k9: duplicate key"},
      {R"({"": 1, "": 2})", ": duplicate key"},
      // Escapes are decoded before comparing.
      {R"({"\u0061": 1, "a": 2})", "a: duplicate key"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const InputError e = ErrorOf(c.text);
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(e.message(), c.message);
  }
}

TEST(JsonReader, SameKeysInDifferentObjectsAreNoDuplicates) {
  // Two large objects with the same keys share the hash set (keyed by object), and small ones
  // compare only within themselves.
  std::string big = "{";
  for (int i = 0; i < 20; ++i)
    big += (i ? ",\"k" : "\"k") + std::to_string(i) + "\": " + std::to_string(i);
  big += "}";
  const std::string text = "[" + big + ", " + big + ", {\"k0\": {\"k0\": 1}}, " + big + "]";
  ExpectSameAsNlohmann(text);
}

TEST(JsonReader, NestingIsBoundedAtTheOpeningBracket) {
  // kMaxDepth levels are read; one more is an error at the bracket that opens it.
  const std::string ok = std::string(kMaxDepth, '[') + std::string(kMaxDepth, ']');
  EXPECT_EQ(Parsed(ok).dump(), ok);
  const std::string deeper = std::string(kMaxDepth + 1, '[') + std::string(kMaxDepth + 1, ']');
  const InputError e = ErrorOf(deeper);
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.column(), kMaxDepth + 1);
  EXPECT_EQ(e.message(),
            "invalid JSON: nesting too deep: expected at most 256 levels of arrays and objects, "
            "found '[' at level 257");
  // Objects count as levels too; a million brackets end at the same place, no stack is used.
  std::string objects;
  for (int i = 0; i < kMaxDepth; ++i) objects += "{\"a\":";
  objects += "{}";
  EXPECT_EQ(ErrorOf(objects).column(), 5 * kMaxDepth + 1);
  EXPECT_EQ(ErrorOf(std::string(1'000'000, '[')).column(), kMaxDepth + 1);
}

TEST(JsonReader, TextsNlohmannRejectsAreRejected) {
  // Mutations of a valid constraint file: every text nlohmann rejects is rejected here too, and
  // every text accepted here reads as nlohmann reads it. (Texts nlohmann accepts and this reader
  // rejects: a NUL byte after the value, a duplicate key.)
  const std::string base =
      "\xEF\xBB\xBF{\"version\": 1, \"constraints\": [{\"frame\": 12, \"effector\": "
      "\"right_hand\", "
      "\"position\": [1.5, -2e3, 0], \"orientation\": {\"quaternion\": [1, 0, 0, 0]}}, "
      "{\"frame\": 3, \"effector\": \"r\\u00e9\", \"offset\": [0, 0, 1]}]}";
  const char replacements[] = {'\0', '"', '\\', '{', '}', '[', ']', ',',  ':',    '0',    '-',
                               '.',  'e', ' ',  'x', 't', 'n', '/', '\n', '\x80', '\xC3', '\xEF'};
  int accepted = 0, rejected = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    for (char r : replacements) {
      for (int op = 0; op < 3; ++op) {  // replace, insert, delete
        std::string text = base;
        if (op == 0) text[i] = r;
        if (op == 1) text.insert(text.begin() + static_cast<std::ptrdiff_t>(i), r);
        if (op == 2) text.erase(i, 1);
        const bool truth = NlohmannAccepts(text);
        bool ours = true;
        try {
          const Document doc = ParseJsonText(text, "m.json");
          EXPECT_EQ(Value(doc).ToNlohmann().dump(), json::parse(text).dump()) << text;
        } catch (const InputError& e) {
          ours = false;
          const bool known_difference = text.find('\0') != std::string::npos ||
                                        e.message().find("duplicate key") != std::string::npos;
          EXPECT_TRUE(!truth || known_difference) << text << "\n" << e.what();
        }
        if (!truth) {
          EXPECT_FALSE(ours) << text;
        }
        (ours ? accepted : rejected)++;
      }
    }
  }
  EXPECT_GT(accepted, 100);
  EXPECT_GT(rejected, 1000);
}

// ---- Schema reader ----

constexpr std::string_view kColours[] = {"red", "green"};
constexpr Key kInner[] = {{"n", kRequired, type::Number({10, "10"})}};
constexpr Key kKeys[] = {
    {"count", kRequired, type::Integer(0, 100, "an integer in [0, 100]")},
    {"colour", kOptional, type::OneOf(kColours)},
    {"name", kOptional, type::String("a name (string)")},
    {"point", kOptional, type::Numbers(2, {1e3, "1e3"})},
    {"inner", kOptional, type::Object()},
    {"list", kOptional, type::Array()},
    {"a", kOptional, type::Any()},
    {"b", kOptional, type::Any()},
};

// Reads a document of the schema above; returns "ok" or the error's what().
std::string Read(std::string_view text) {
  try {
    const Document doc = ParseJsonText(text, "s.json");
    const Object o = Value(doc).AsObject(kKeys);
    o.Integer("count");
    if (o.Has("colour")) o.OneOf("colour");
    if (const auto inner = o.Find("inner")) inner->AsObject(kInner).Number("n");
    if (const auto list = o.Find("list")) {
      for (const Value e : list->AsArray()) e.AsNumbers<2>(type::Numbers(2));
    }
    if (o.Has("a") || o.Has("b")) o.ExactlyOneOf("a", "b");
    return "ok";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 0) << e.what();
    return e.what();
  }
}

TEST(SchemaReader, EveryMessageKindHasOneWording) {
  struct Case {
    const char* text;
    const char* what;
  };
  const Case cases[] = {
      {R"({"count": 3})", "ok"},
      {R"([1])", "s.json: error: expected a JSON object at the top level, found an array of 1"},
      {R"("x")", "s.json: error: expected a JSON object at the top level, found string \"x\""},
      {R"({})", "s.json: error: count: missing; expected an integer in [0, 100]"},
      {R"({"count": 3, "size": 1})",
       "s.json: error: size: unknown key; expected one of count, colour, name, point, inner, list, "
       "a, b"},
      // The first unknown key in file order.
      {R"({"zz": 1, "count": 3, "aa": 1})",
       "s.json: error: zz: unknown key; expected one of count, colour, name, point, inner, list, "
       "a, b"},
      {R"({"count": 101})", "s.json: error: count: expected an integer in [0, 100], found 101"},
      {R"({"count": -1})", "s.json: error: count: expected an integer in [0, 100], found -1"},
      {R"({"count": 2.0})", "s.json: error: count: expected an integer in [0, 100], found 2.0"},
      {R"({"count": 1e1})", "s.json: error: count: expected an integer in [0, 100], found 10.0"},
      {R"({"count": 18446744073709551615})",
       "s.json: error: count: expected an integer in [0, 100], found 18446744073709551615"},
      {R"({"count": true})", "s.json: error: count: expected an integer in [0, 100], found true"},
      {R"({"count": 1, "colour": "blue"})",
       "s.json: error: colour: expected one of red, green, found string \"blue\""},
      {R"({"count": 1, "colour": 3})",
       "s.json: error: colour: expected one of red, green, found 3"},
      {R"({"count": 1, "name": null})",
       "s.json: error: name: expected a name (string), found null"},
      {R"({"count": 1, "point": [1]})", "s.json: error: point: expected 2 numbers, found 1"},
      {R"({"count": 1, "point": {}})", "s.json: error: point: expected 2 numbers, found an object"},
      {R"({"count": 1, "point": [1, "2"]})",
       "s.json: error: point[1]: expected a number, found string \"2\""},
      {R"({"count": 1, "point": [1, -1001]})",
       "s.json: error: point[1]: expected a number of magnitude at most 1e3, found -1001"},
      {R"({"count": 1, "inner": []})",
       "s.json: error: inner: expected an object, found an array of 0"},
      {R"({"count": 1, "inner": {}})", "s.json: error: inner.n: missing; expected a number"},
      {R"({"count": 1, "inner": {"n": 11}})",
       "s.json: error: inner.n: expected a number of magnitude at most 10, found 11"},
      {R"({"count": 1, "inner": {"n": 1, "m": 2}})",
       "s.json: error: inner.m: unknown key; expected one of n"},
      {R"({"count": 1, "list": {}})", "s.json: error: list: expected an array, found an object"},
      {R"({"count": 1, "list": [[1, 2], [3, 4], [5]]})",
       "s.json: error: list[2]: expected 2 numbers, found 1"},
      {R"({"count": 1, "a": 1, "b": {}})",
       "s.json: error: expected exactly one of a and b, found both"},
      // Declaration order: count's problem comes first, whatever the file's order.
      {R"({"point": [1], "count": -1})",
       "s.json: error: count: expected an integer in [0, 100], found -1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_EQ(Read(c.text), c.what);
  }
}

TEST(SchemaReader, LongStringsAreShortenedAtACharacterBoundary) {
  // 36 ASCII bytes, then 2-byte characters: the cut at byte 37 would split one.
  const std::string name = std::string(36, 'a') + "\xC3\xA9\xC3\xA9\xC3\xA9";
  EXPECT_EQ(Read(R"({"count": 1, "colour": ")" + name + "\"}"),
            "s.json: error: colour: expected one of red, green, found string \"" +
                std::string(36, 'a') + "...\"");
}

TEST(SchemaReader, MapsAndArraysVisitInFileOrderWithPaths) {
  const Document doc = ParseJsonText(R"({"m": {"z": [1, [2, {"q": 3}]], "a": 2}})", "p.json");
  const auto members = Value(doc).AsMap(type::Object()).at(0).second.AsMap(type::Object());
  ASSERT_EQ(members.size(), 2u);
  EXPECT_EQ(members[0].first, "z");
  EXPECT_EQ(members[1].first, "a");
  EXPECT_EQ(members[1].second.path(), "m.a");
  std::vector<std::string> paths;
  for (const Value e : members[0].second.AsArray()) paths.push_back(e.path());
  EXPECT_EQ(paths, (std::vector<std::string>{"m.z[0]", "m.z[1]"}));
  try {
    for (const Value e : members[0].second.AsArray()) {
      if (e.is_array()) {
        for (const Value f : e.AsArray()) {
          if (f.is_object()) f.AsMap(type::Object()).at(0).second.AsString();
        }
      }
    }
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "p.json: error: m.z[1][1].q: expected a string, found 3");
  }
}

TEST(SchemaReader, FailAtNamesAnAbsentKey) {
  const Document doc = ParseJsonText(R"({"count": 1, "inner": {"n": 1}})", "f.json");
  const Object o = Value(doc).AsObject(kKeys);
  const Object inner = o.Get("inner").AsObject(kInner);
  EXPECT_EQ(inner.path(), "inner");
  try {
    o.FailAt("name", "missing; expected a name beside inner");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "f.json: error: name: missing; expected a name beside inner");
  }
  try {
    o.Get("name");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "f.json: error: name: missing; expected a name (string)");
  }
}

TEST(SchemaReader, NumberTextIsTheShortestRoundTrip) {
  EXPECT_EQ(NumberText(0.0), "0.0");
  EXPECT_EQ(NumberText(1e-12), "1e-12");
  EXPECT_EQ(NumberText(1e308), "1e+308");
  EXPECT_EQ(NumberText(0.1), "0.1");
  EXPECT_EQ(std::stod(NumberText(0.30000000000000004)), 0.30000000000000004);
}

}  // namespace
}  // namespace mwarp::json_text
