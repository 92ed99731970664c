// Reading and validating JSON input files: MB/s of constraints::Parse on a generated 50 MB
// constraint file (523,000 constraints, tests/json/generated_json.h), beside the MB/s of merely
// touching the same bytes in the same run, and the worst case for the old reader: 100k,
// 200k and 400k empty objects in the constraints array (rejected after parsing).
//
//   json_bench --benchmark_min_time=1
//
// BM_CopyBytes:           std::string copy of the 50 MB text (memcpy).
// BM_MemchrLines:         counts the text's lines with memchr (a scan that reads every byte).
// BM_ParseJsonText:       json_text::ParseJsonText alone (syntax, duplicate keys, the DOM).
// BM_ConstraintsParse:    constraints::Parse: ParseJsonText + the schema checks of every
//                         constraint (what `mwarp check` does before it looks at the clip).
// BM_EmptyObjects/N:      constraints::Parse of {"version": 1, "constraints": [{}, {}, ...]}
//                         with N objects, to its error ("constraints[0].frame: missing; ...").
// BM_NlohmannSaxNull:     nlohmann::json::sax_parse of the 50 MB text with a handler that ignores
//                         every event: nlohmann's lexer and parser alone.
// BM_NlohmannSaxDocument: the same events built into ParseJsonText's Document layout (nodes,
//                         strings, duplicate keys, depth limit), reading the text through an
//                         iterator that publishes its position (what a SAX-based ParseJsonText
//                         needs for the depth limit's position and to tell a NUL byte, which
//                         nlohmann takes for the end, from the end): the least such a reader would
//                         cost, before any of its error messages.
// The MB_per_s counter is 10^6 bytes of input per second.
//
// Whether ParseJsonText should be built on nlohmann's SAX parser (kept if that is more than 1.5x
// slower): compare BM_NlohmannSaxDocument with BM_ParseJsonText in one run, repetitions
// interleaved (README, Performance):
//
//   json_bench --benchmark_filter='ParseJsonText|NlohmannSax' --benchmark_min_time=1
//              --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
//              --benchmark_report_aggregates_only=true
//
// Figures on this project's 2-core machine (Release, medians of 3; before: the same program built
// at 847630a, nlohmann's callback parser, one run each):
//                          before              after
//   BM_CopyBytes           1.6 GB/s            1.6 GB/s
//   BM_MemchrLines         3.9 GB/s            4.3 GB/s
//   BM_ParseJsonText       101 s  (0.53 MB/s)  212 ms (235 MB/s)
//   BM_ConstraintsParse    122 s  (0.50 MB/s)  383 ms (130 MB/s)
//   BM_EmptyObjects/100k   1.9 s               0.69 ms
//   BM_EmptyObjects/200k   12.8 s              1.43 ms
//   BM_EmptyObjects/400k   62 s                2.88 ms
#include <benchmark/benchmark.h>

#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "constraints/constraints.h"
#include "core/error.h"
#include "json/generated_json.h"
#include "json/json.h"

namespace {

using namespace mwarp;

constexpr int kConstraints = 523'000;  // the 50 MB file

const std::string& Text() {
  static const std::string text = testdata::GenerateConstraintFile(kConstraints);
  return text;
}

void SetRate(benchmark::State& state, std::size_t bytes) {
  const double total = static_cast<double>(bytes) * static_cast<double>(state.iterations());
  state.SetBytesProcessed(static_cast<int64_t>(total));
  state.counters["MB_per_s"] = benchmark::Counter(total / 1e6, benchmark::Counter::kIsRate);
}

void BM_CopyBytes(benchmark::State& state) {
  for (auto _ : state) {
    std::string copy = Text();
    benchmark::DoNotOptimize(copy.data());
    benchmark::ClobberMemory();
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_CopyBytes)->Unit(benchmark::kMillisecond);

void BM_MemchrLines(benchmark::State& state) {
  const std::string& text = Text();
  for (auto _ : state) {
    std::size_t lines = 0;
    const char* p = text.data();
    const char* end = p + text.size();
    while (const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p))) {
      ++lines;
      p = static_cast<const char*>(nl) + 1;
    }
    benchmark::DoNotOptimize(lines);
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_MemchrLines)->Unit(benchmark::kMillisecond);

void BM_ParseJsonText(benchmark::State& state) {
  for (auto _ : state) {
    json_text::Document doc = json_text::ParseJsonText(Text(), "generated.json");
    benchmark::DoNotOptimize(&doc);
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_ParseJsonText)->Unit(benchmark::kMillisecond);

// ---- nlohmann's SAX parser, the alternative to ParseJsonText ----

// Every event ignored: the cost of nlohmann's lexer and parser alone (the least a SAX-based
// reader pays).
struct NullSax {
  using json = nlohmann::json;
  bool null() { return true; }
  bool boolean(bool) { return true; }
  bool number_integer(json::number_integer_t) { return true; }
  bool number_unsigned(json::number_unsigned_t) { return true; }
  bool number_float(json::number_float_t, const json::string_t&) { return true; }
  bool string(json::string_t&) { return true; }
  bool binary(json::binary_t&) { return true; }
  bool start_object(std::size_t) { return true; }
  bool key(json::string_t&) { return true; }
  bool end_object() { return true; }
  bool start_array(std::size_t) { return true; }
  bool end_array() { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) {
    return false;
  }
};

// The events built into ParseJsonText's representation (json/json.h: one Node per value and key
// in document order, parent links, sizes, subtree ends, the decoded strings in one buffer), with
// its duplicate-key check (a scan of the earlier keys up to 8 members, a hash set beyond) and its
// depth limit: the work a SAX-based ParseJsonText would do on a valid file. Positions (which a
// SAX handler is not given) and messages are left out, so this is a lower bound of that reader.
class DocumentSax {
 public:
  using json = nlohmann::json;
  using Node = json_text::detail::Node;
  using Kind = Node::Kind;

  explicit DocumentSax(std::size_t text_size) { nodes_.reserve(text_size / 4 + 4); }

  bool null() { return Value(Kind::kNull); }
  bool boolean(bool b) { return Value(b ? Kind::kTrue : Kind::kFalse); }
  bool number_integer(json::number_integer_t v) {
    return Value(Kind::kInteger, std::bit_cast<std::uint64_t>(v));
  }
  bool number_unsigned(json::number_unsigned_t v) { return Value(Kind::kUnsigned, v); }
  bool number_float(json::number_float_t v, const json::string_t&) {
    return Value(Kind::kFloat, std::bit_cast<std::uint64_t>(v));
  }
  bool string(json::string_t& s) {
    Value(Kind::kString);
    Text(s);
    return true;
  }
  bool binary(json::binary_t&) { return false; }
  bool start_object(std::size_t) { return Open(Kind::kObject); }
  bool key(json::string_t& s) {
    const std::uint32_t object = stack_.back();
    const auto key = Push(Kind::kKey, object);
    Text(s);
    const bool fresh = CheckDuplicate(object, key);
    ++nodes_[object].size;
    return fresh;
  }
  bool end_object() { return Close(); }
  bool start_array(std::size_t) { return Open(Kind::kArray); }
  bool end_array() { return Close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) {
    return false;
  }

  std::size_t size() const { return nodes_.size(); }

 private:
  std::uint32_t Push(Kind kind, std::uint32_t parent) {
    const auto index = static_cast<std::uint32_t>(nodes_.size());
    Node n;
    n.kind = kind;
    n.parent = parent;
    nodes_.push_back(n);
    return index;
  }
  // A value in the current container (an array counts it; an object counted its key).
  bool Value(Kind kind, std::uint64_t bits = 0) {
    const std::uint32_t parent = stack_.empty() ? Node::kNoParent : stack_.back();
    Push(kind, parent);
    nodes_.back().bits = bits;
    if (in_array_) ++nodes_[parent].size;
    return true;
  }
  void Text(const std::string& s) {
    nodes_.back().end = static_cast<std::uint32_t>(strings_.size());
    nodes_.back().size = static_cast<std::uint32_t>(s.size());
    strings_ += s;
  }
  bool Open(Kind kind) {
    if (stack_.size() >= static_cast<std::size_t>(json_text::kMaxDepth)) return false;
    Value(kind);
    stack_.push_back(static_cast<std::uint32_t>(nodes_.size() - 1));
    in_array_ = kind == Kind::kArray;
    return true;
  }
  bool Close() {
    nodes_[stack_.back()].end = static_cast<std::uint32_t>(nodes_.size());
    stack_.pop_back();
    in_array_ = !stack_.empty() && nodes_[stack_.back()].kind == Kind::kArray;
    return true;
  }
  std::string_view KeyOf(std::uint32_t key) const {
    return std::string_view(strings_).substr(nodes_[key].end, nodes_[key].size);
  }
  std::uint32_t SubtreeEnd(std::uint32_t i) const {
    const Kind k = nodes_[i].kind;
    return k == Kind::kArray || k == Kind::kObject ? nodes_[i].end : i + 1;
  }
  struct KeyHash {
    const DocumentSax* sax;
    std::size_t operator()(std::uint32_t key) const {
      return std::hash<std::string_view>()(sax->KeyOf(key)) ^
             (std::size_t{sax->nodes_[key].parent} * 0x9E3779B97F4A7C15ull);
    }
  };
  struct KeyEqual {
    const DocumentSax* sax;
    bool operator()(std::uint32_t a, std::uint32_t b) const {
      return sax->nodes_[a].parent == sax->nodes_[b].parent && sax->KeyOf(a) == sax->KeyOf(b);
    }
  };
  bool CheckDuplicate(std::uint32_t object, std::uint32_t key) {
    const std::uint32_t members = nodes_[object].size;
    const std::string_view name = KeyOf(key);
    if (members < 8) {
      for (std::uint32_t c = object + 1; c != key; c = SubtreeEnd(c + 1)) {
        if (KeyOf(c) == name) return false;
      }
      return true;
    }
    if (!large_keys_) large_keys_.emplace(64, KeyHash{this}, KeyEqual{this});
    if (members == 8) {
      for (std::uint32_t c = object + 1; c != key; c = SubtreeEnd(c + 1)) large_keys_->insert(c);
    }
    return large_keys_->insert(key).second;
  }

  std::vector<Node> nodes_;
  std::string strings_;
  std::vector<std::uint32_t> stack_;  // open arrays and objects
  bool in_array_ = false;             // the innermost open container is an array
  std::optional<std::unordered_set<std::uint32_t, KeyHash, KeyEqual>> large_keys_;
};

// An iterator over the text for nlohmann's input adapter that keeps its position in a shared
// cursor, so that a handler can tell where the lexer is (nlohmann gives a handler no position but
// parse_error's): the depth limit names the opening bracket, and a NUL byte (which nlohmann takes
// for the end of the input) must be told from the end. Both iterators of a pair point at cursors:
// the reading one at the shared position, the end one at a constant.
class TrackingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  explicit TrackingIterator(const char** cursor) : cursor_(cursor) {}
  reference operator*() const { return **cursor_; }
  TrackingIterator& operator++() {
    ++*cursor_;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++*cursor_;
    return old;
  }
  bool operator==(const TrackingIterator& other) const { return *cursor_ == *other.cursor_; }
  bool operator!=(const TrackingIterator& other) const { return *cursor_ != *other.cursor_; }

 private:
  const char** cursor_;
};

void BM_NlohmannSaxNull(benchmark::State& state) {
  const std::string& text = Text();
  for (auto _ : state) {
    NullSax sax;
    if (!nlohmann::json::sax_parse(text.data(), text.data() + text.size(), &sax)) {
      state.SkipWithError("nlohmann rejected the text");
      return;
    }
  }
  SetRate(state, text.size());
}
BENCHMARK(BM_NlohmannSaxNull)->Unit(benchmark::kMillisecond);

void BM_NlohmannSaxDocument(benchmark::State& state) {
  const std::string& text = Text();
  for (auto _ : state) {
    const char* cursor = text.data();
    const char* end = text.data() + text.size();  // never moved: nlohmann only compares with it
    DocumentSax sax(text.size());
    if (!nlohmann::json::sax_parse(TrackingIterator(&cursor), TrackingIterator(&end), &sax)) {
      state.SkipWithError("nlohmann rejected the text");
      return;
    }
    benchmark::DoNotOptimize(sax.size());
    benchmark::DoNotOptimize(cursor);
  }
  SetRate(state, text.size());
}
BENCHMARK(BM_NlohmannSaxDocument)->Unit(benchmark::kMillisecond);

void BM_ConstraintsParse(benchmark::State& state) {
  std::size_t n = 0;
  for (auto _ : state) {
    const constraints::ConstraintSet set = constraints::Parse(Text(), "generated.json");
    n = set.constraints.size();
    benchmark::DoNotOptimize(set.constraints.data());
  }
  if (n != static_cast<std::size_t>(kConstraints)) {
    std::fprintf(stderr, "json_bench: parsed %zu constraints, expected %d\n", n, kConstraints);
    std::exit(1);
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_ConstraintsParse)->Unit(benchmark::kMillisecond);

void BM_EmptyObjects(benchmark::State& state) {
  const std::string text = testdata::GenerateEmptyObjects(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    try {
      constraints::Parse(text, "empty_objects.json");
      std::fprintf(stderr, "json_bench: empty objects accepted\n");
      std::exit(1);
    } catch (const InputError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
  SetRate(state, text.size());
}
BENCHMARK(BM_EmptyObjects)->Arg(100'000)->Arg(200'000)->Arg(400'000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
