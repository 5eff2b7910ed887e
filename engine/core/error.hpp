#pragma once
// Errors that reach the user. InputError is bad input (exit code 2 at the CLI); its message says what is
// wrong, and the caller prefixes where (file, op index).
#include <stdexcept>
#include <string>

namespace plushie {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The simulation or fitting produced something unusable (NaN, a broken pattern). The document is rolled back.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace plushie
