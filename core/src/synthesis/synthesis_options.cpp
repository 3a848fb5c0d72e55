#include "surfsynth/synthesis/synthesis_options.hpp"

#include <cmath>
#include <sstream>

#include "surfsynth/base/errors.hpp"

namespace surfsynth {
namespace {

template <class Mode, size_t N>
const char* name_of(const std::array<ModeName<Mode>, N>& names, Mode mode) {
  for (const auto& n : names)
    if (n.mode == mode) return n.name;
  return "?";
}

template <class Mode, size_t N>
Mode parse(const std::array<ModeName<Mode>, N>& names, const char* what, const std::string& name) {
  for (const auto& n : names)
    if (name == n.name) return n.mode;
  std::string choices;
  for (size_t i = 0; i < N; ++i) {
    if (i) choices += ", ";
    choices.append("'").append(names[i].name).append("'");
  }
  throw InputError(std::string(what) + " must be one of " + choices + ", got '" + name + "'");
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

const char* to_string(SamplingMode mode) { return name_of(kSamplingModes, mode); }
const char* to_string(SearchMode mode) { return name_of(kSearchModes, mode); }
const char* to_string(Continuation mode) { return name_of(kContinuations, mode); }
SamplingMode parse_sampling_mode(const std::string& name) { return parse(kSamplingModes, "sampling", name); }
SearchMode parse_search_mode(const std::string& name) { return parse(kSearchModes, "search", name); }
Continuation parse_continuation(const std::string& name) { return parse(kContinuations, "continuation", name); }

const SynthesisField* find_synthesis_field(const std::string& name) {
  for (const SynthesisField& f : kSynthesisFields)
    if (name == f.name) return &f;
  return nullptr;
}

void check_synthesis_options(const SynthesisOptions& options) {
  for (const SynthesisField& f : kSynthesisFields) {
    double value = 0;
    bool number = true;
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(options.*member)>;
          if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) value = double(options.*member);
          else number = false;
        },
        f.member);
    if (number && !(value >= f.lowest && value <= f.highest))  // NaN fails too
      throw InputError(std::string(f.name) + " must be between " + number_text(f.lowest) + " and " +
                       number_text(f.highest) + ", got " + number_text(value));
  }
}

}  // namespace surfsynth
