#pragma once
// An options struct's field table: one row per option a caller sets (its name, the member, the range a
// number must lie in, what it does), from which the struct's check, its Python binding (one attribute
// per row) and the package's keyword checks and docs come, so that an option is written once. Modes are
// enum classes with one name table each (ModeName); a mode's row has no range.
#include <array>
#include <cstdint>
#include <sstream>
#include <string>
#include <type_traits>
#include <variant>

#include "surfsynth/base/errors.hpp"

namespace surfsynth {

template <class Mode>
struct ModeName {
  Mode mode;
  const char* name;
};

template <class Options, class... Types>
struct OptionField {
  using Member = std::variant<Types Options::*...>;
  const char* name;
  Member member;
  double lowest, highest;  // a number lies in [lowest, highest], or in (lowest, highest) when open
  const char* doc;
  bool open = false;
};

template <class Mode, size_t N>
const char* mode_name(const std::array<ModeName<Mode>, N>& names, Mode mode) {
  for (const auto& n : names)
    if (n.mode == mode) return n.name;
  return "?";
}

// The mode called `name`; InputError naming `what` and every choice otherwise.
template <class Mode, size_t N>
Mode parse_mode(const std::array<ModeName<Mode>, N>& names, const char* what, const std::string& name) {
  for (const auto& n : names)
    if (name == n.name) return n.mode;
  std::string choices;
  for (size_t i = 0; i < N; ++i) {
    if (i) choices += ", ";
    choices.append("'").append(names[i].name).append("'");
  }
  throw InputError(std::string(what) + " must be one of " + choices + ", got '" + name + "'");
}

// The row of `table` called `name`, or null.
template <class Table>
const typename Table::value_type* find_field(const Table& table, const std::string& name) {
  for (const auto& f : table)
    if (name == f.name) return &f;
  return nullptr;
}

inline std::string option_number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Throws InputError naming the first number of `table` outside its range in `options`.
template <class Table, class Options>
void check_fields(const Table& table, const Options& options) {
  for (const auto& f : table) {
    double value = 0;
    bool number = false;
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(options.*member)>;
          if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) value = double(options.*member), number = true;
        },
        f.member);
    const bool inside = f.open ? value > f.lowest && value < f.highest : value >= f.lowest && value <= f.highest;
    if (number && !inside)  // NaN is never inside
      throw InputError(std::string(f.name) + " must be " + (f.open ? "strictly " : "") + "between " +
                       option_number_text(f.lowest) + " and " + option_number_text(f.highest) + ", got " +
                       option_number_text(value));
  }
}

}  // namespace surfsynth
