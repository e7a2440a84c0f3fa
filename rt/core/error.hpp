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

// The file is not audio at all (as opposed to audio that is damaged or out of range): the web server
// answers 415 for it, 400 for other input errors.
class NotAudioError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace d2m
