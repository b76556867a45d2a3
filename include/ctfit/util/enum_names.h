#pragma once
// Names of enum values for messages, JSON and the command line: one table per
// enum, read both ways, instead of a switch per direction.

#include <cstddef>
#include <optional>
#include <string_view>

namespace ctfit {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

// The name of `value` in `table`, or `unknown` where it has none.
template <typename E, size_t N>
constexpr const char* NameOf(E value, const EnumName<E> (&table)[N], const char* unknown = "?") {
  for (const EnumName<E>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return unknown;
}

// The value named `name` in `table`, if any.
template <typename E, size_t N>
std::optional<E> ValueOf(std::string_view name, const EnumName<E> (&table)[N]) {
  for (const EnumName<E>& entry : table) {
    if (name == entry.name) return entry.value;
  }
  return std::nullopt;
}

}  // namespace ctfit
