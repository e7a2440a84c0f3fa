#pragma once
// Error kinds that decide the exit code: bad input (the user's file or arguments) is exit 2,
// anything else that escapes is an internal failure, exit 1.
#include <stdexcept>
#include <string>

namespace d2m {

// Raised for anything wrong with what the user gave us: malformed files, bad options, unusable data.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace d2m
