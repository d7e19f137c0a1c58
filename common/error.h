// Two tiers of failure (see docs/architecture.md):
//  - clasp::Error, thrown through CLASP_CHECK*, for anything a caller or a file can get wrong
//    (bad arguments, corrupt input). Library code never calls exit(); the daemon turns an Error
//    into an error reply and keeps serving.
//  - CLASP_ASSERT, which aborts with file and line, for our own invariants (bugs).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

namespace clasp {

/// Caller-facing error categories; the wire protocol's status codes mirror these.
enum class ErrorCode : int {
  kInvalidArgument = 1,  // malformed request, wrong shape, NaN, out of range
  kNotFound = 2,         // unknown id, missing file
  kCorrupt = 3,          // bad magic, checksum mismatch, truncated file
  kUnsupported = 4,      // wrong version, optional operation not implemented
  kIo = 5,               // the OS refused a read or write
  kBusy = 6,             // overloaded; retry later
  kInternal = 7,
};

const char* error_code_name(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

namespace detail {
[[noreturn]] void assert_fail(const char* expr, const char* file, int line, const std::string& msg);
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}
}  // namespace detail

}  // namespace clasp

/// Throws clasp::Error(code, message...) unless cond holds. The message is built only on failure.
#define CLASP_CHECK_CODE(cond, code, ...)                                     \
  do {                                                                        \
    if (!(cond)) throw ::clasp::Error((code), ::clasp::detail::concat(__VA_ARGS__)); \
  } while (0)

/// Throws an kInvalidArgument clasp::Error unless cond holds.
#define CLASP_CHECK(cond, ...) CLASP_CHECK_CODE(cond, ::clasp::ErrorCode::kInvalidArgument, __VA_ARGS__)

/// Aborts with file and line: for internal invariants only, never for user input.
#define CLASP_ASSERT(cond, ...)                                                          \
  do {                                                                                   \
    if (!(cond))                                                                         \
      ::clasp::detail::assert_fail(#cond, __FILE__, __LINE__, ::clasp::detail::concat("" __VA_OPT__(,) __VA_ARGS__)); \
  } while (0)
