#pragma once
/// Typed errors the library throws; the command line maps each kind to its exit code.
#include <stdexcept>
#include <string>

namespace lamina {

/// Exit codes of the command line (DESIGN §6.1).
enum class ErrorKind : int {
  Simulation = 1,     ///< non-finite state, solver breakdown
  Usage = 2,          ///< bad command line
  InvalidScene = 65,  ///< scene file does not validate
  MissingInput = 66,  ///< a scene, texture or mesh file does not exist
  Io = 74,            ///< reading or writing failed
  Interrupted = 130,  ///< SIGINT/SIGTERM: the frame was finished and saved
};

/// An error with a kind, a place (file, JSON pointer, frame/stage) and a message that says
/// what was found and what was expected.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string where, const std::string& message)
      : std::runtime_error(where.empty() ? message : where + ": " + message),
        kind_(kind),
        where_(std::move(where)) {}
  ErrorKind kind() const { return kind_; }
  const std::string& where() const { return where_; }
  int exit_code() const { return static_cast<int>(kind_); }

 private:
  ErrorKind kind_;
  std::string where_;
};

}  // namespace lamina
