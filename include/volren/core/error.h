#pragma once
// The error channel for bad data and bad input (a user's problem, not a bug).
//
// Every function of the library that reads a file, parses a scene or validates a parameter reports a problem
// by throwing volren::Error with a one-line message that names the file or key and says what was wrong. The
// CLI turns it into that line on stderr and a non-zero exit. Contract violations (bugs) are asserted instead.

#include <stdexcept>
#include <string>

namespace volren {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace volren
