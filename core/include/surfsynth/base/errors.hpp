#pragma once
// Errors the core throws. The core never prints, aborts or exits: every failure is one of these.
#include <stdexcept>
#include <string>

namespace surfsynth {

// Bad input from the caller (mesh, image or parameter). Bound to Python's ValueError.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The caller's progress callback asked to stop. Nothing half-made is returned.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("surfsynth: cancelled by the progress callback") {}
};

// An internal invariant failed: a bug, reported with where it happened instead of aborting.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

#define SURFSYNTH_CHECK(cond, msg)                                                        \
  do {                                                                                    \
    if (!(cond))                                                                          \
      throw ::surfsynth::InternalError(std::string(__FILE__) + ":" + std::to_string(__LINE__) + \
                                       ": " + (msg));                                     \
  } while (0)

}  // namespace surfsynth
