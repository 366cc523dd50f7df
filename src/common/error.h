// Errors that leave lamina's executables, with the exit code each one maps to.
//
// Every error message is one line that names the file or flag and the problem,
// e.g. "head.nrrd: header promises 409600 bytes of voxels, file holds 1024".
#pragma once

#include <stdexcept>
#include <string>

#include "lamina/common/quote.h"

namespace lamina {

// Exit codes, a public interface: 0 success, 1 bad input, 2 usage, 3 GL.
enum class ErrorKind {
  bad_input = 1,   // a file, format, transfer function or data value we cannot use
  usage = 2,       // a command-line flag that is missing, unknown or malformed
  gl = 3,          // a GL context, capability or call that failed
};

// The message is escaped (common/quote.h) so that it stays one printable line
// even where a file name or a quoted piece of input holds control characters.
struct Error : std::runtime_error {
  ErrorKind kind;
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(escape_for_message(message)), kind(kind) {}
};

// "SOURCE: PROBLEM" as a bad-input error; SOURCE is usually a file path.
[[noreturn]] inline void throw_bad_input(const std::string& source, const std::string& problem) {
  throw Error(ErrorKind::bad_input, source + ": " + problem);
}
[[noreturn]] inline void throw_usage(const std::string& flag, const std::string& problem) {
  throw Error(ErrorKind::usage, flag + ": " + problem);
}
[[noreturn]] inline void throw_gl(const std::string& what, const std::string& problem) {
  throw Error(ErrorKind::gl, what + ": " + problem);
}

}  // namespace lamina
