// Error types shared by the library and the command line.
//
// armtune throws for misuse and bad configuration and returns values for
// expected outcomes (a diverged simulation is a SimStatus, not an exception).
//   InputError  - the user's input is wrong (problem file, flag, gains file);
//                 the message names the file, key or flag and what was
//                 expected. The command line maps it to exit status 2.
//   OutputError - the output cannot be written (the message names the path);
//                 exit status 1.
//   std::logic_error - a bug in armtune itself; exit status 1.
#pragma once

#include <stdexcept>
#include <string>

namespace armtune {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace armtune
