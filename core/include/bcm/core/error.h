// Errors of the bcm library.
//
// Every public function that rejects its input throws InputError (a
// std::invalid_argument) before it changes any state; its message names the
// place, the thing, the value and the rule. Errors in files are ParseError,
// which also carries the path, the 1-based line and the field. A broken
// internal invariant throws InvariantError (a std::logic_error) with the
// source file and line, in every build type (BCM_CHECK).
//
// Tools map InputError to exit code 2 and everything else to 1.
//
//   try {
//     auto log = bcm::estimation::ReadLog("run.jsonl");
//   } catch (const bcm::ParseError& e) {
//     std::cerr << "error: " << e.what() << "\n";  // "run.jsonl:12: field ..."
//   }
#ifndef BCM_CORE_ERROR_H_
#define BCM_CORE_ERROR_H_

#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>

namespace bcm {

// Bad input at a public function: the caller's fault, nothing was changed.
class InputError : public std::invalid_argument {
 public:
  explicit InputError(const std::string& what) : std::invalid_argument(what) {}
};

// Bad content in a file (or stream): path, 1-based line (0 = the file as a
// whole) and the field that was wrong (empty when the whole line was).
class ParseError : public InputError {
 public:
  ParseError(std::string path, std::size_t line, std::string field, const std::string& message);

  const std::string& path() const { return path_; }
  std::size_t line() const { return line_; }
  const std::string& field() const { return field_; }
  // The message without the "path:line: field 'f': " prefix.
  const std::string& message() const { return message_; }

 private:
  std::string path_;
  std::size_t line_;
  std::string field_;
  std::string message_;
};

// A file that cannot be opened, read or written (missing, a directory, no
// permission, disk full). Not an InputError when it is a write failure.
class IoError : public std::runtime_error {
 public:
  explicit IoError(const std::string& what) : std::runtime_error(what) {}
};

// A broken internal invariant: a bug in bcm, not in the caller's input.
class InvariantError : public std::logic_error {
 public:
  explicit InvariantError(const std::string& what) : std::logic_error(what) {}
};

namespace internal {
[[noreturn]] void FailCheck(const char* file,
                            int line,
                            const char* condition,
                            const std::string& message);
}  // namespace internal

}  // namespace bcm

// BCM_CHECK(condition, message): throws bcm::InvariantError naming the
// source file and line, the condition and the message when condition is
// false, in every build type. The message is streamed, so it may join
// values: BCM_CHECK(i < n, "index " << i << " of " << n).
#define BCM_CHECK(condition, message)                                                      \
  do {                                                                                     \
    if (!(condition)) {                                                                    \
      std::ostringstream bcm_check_stream_;                                                \
      bcm_check_stream_ << message;                                                        \
      ::bcm::internal::FailCheck(__FILE__, __LINE__, #condition, bcm_check_stream_.str()); \
    }                                                                                      \
  } while (false)

#endif  // BCM_CORE_ERROR_H_
