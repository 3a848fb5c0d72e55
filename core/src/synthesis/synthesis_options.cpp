#include "surfsynth/synthesis/synthesis_options.hpp"

namespace surfsynth {

const char* to_string(SamplingMode mode) { return mode_name(kSamplingModes, mode); }
const char* to_string(SearchMode mode) { return mode_name(kSearchModes, mode); }
const char* to_string(Continuation mode) { return mode_name(kContinuations, mode); }
SamplingMode parse_sampling_mode(const std::string& name) { return parse_mode(kSamplingModes, "sampling", name); }
SearchMode parse_search_mode(const std::string& name) { return parse_mode(kSearchModes, "search", name); }
Continuation parse_continuation(const std::string& name) { return parse_mode(kContinuations, "continuation", name); }

}  // namespace surfsynth
