// Names of enum values, in one shape for every enum whose values have names in files, on the
// command line or in reports: one constexpr table of {value, name} pairs beside the enum (e.g.
// ik::kSwivelModes in ik/arm.h), and the lookups below over it. Each enum's names are spelled in
// that table only; parsers, writers and help texts ask it.
//
// Names are ASCII and case-sensitive ("keep", not "Keep"). A table lists every value once, in the
// order help texts show them.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace mwarp {

template <class E>
struct Named {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
using NameTable = std::array<Named<E>, N>;

// The name of `value`; MWARP_ASSERT-free: a value missing from its table (a bug) gives "?".
template <class E, std::size_t N>
constexpr std::string_view NameOf(const NameTable<E, N>& table, E value) {
  for (const Named<E>& n : table) {
    if (n.value == value) return n.name;
  }
  return "?";
}

// The value named `name`, or nullopt.
template <class E, std::size_t N>
constexpr std::optional<E> ValueOf(const NameTable<E, N>& table, std::string_view name) {
  for (const Named<E>& n : table) {
    if (n.name == name) return n.value;
  }
  return std::nullopt;
}

// Every name in table order, joined by `separator`: "keep, relative, table" or "keep|relative".
template <class E, std::size_t N>
std::string NameList(const NameTable<E, N>& table, std::string_view separator = ", ") {
  std::string out;
  for (const Named<E>& n : table) {
    if (!out.empty()) out += separator;
    out += n.name;
  }
  return out;
}

// Every name in table order, as an array of views (json_text::type::OneOf, CLI11's IsMember).
template <class E, std::size_t N>
constexpr std::array<std::string_view, N> Names(const NameTable<E, N>& table) {
  std::array<std::string_view, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = table[i].name;
  return out;
}

}  // namespace mwarp
