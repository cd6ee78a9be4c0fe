#include "bcm/core/line_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "bcm/core/error.h"

namespace bcm {

struct LineReader::Impl {
  gzFile file = nullptr;
  std::string buffer;        // bytes read but not yet returned
  std::size_t position = 0;  // start of the unreturned bytes in buffer
  // buffer[position, scanned) holds no newline: a long line is searched
  // once, not again from its start after each chunk (a 200 MB line took
  // 14.7 s).
  std::size_t scanned = 0;
  bool eof = false;
};

void RequireRegularFile(const std::string& path, const std::string& what) {
  struct stat info {};
  if (path.empty()) throw InputError(what + ": empty path");
  if (::stat(path.c_str(), &info) != 0) {
    throw InputError(what + " '" + path + "': " + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) {
    throw InputError(what + " '" + path + "' is a directory, not a file");
  }
  if (!S_ISREG(info.st_mode)) {
    throw InputError(what + " '" + path + "' is not a regular file");
  }
}

LineReader::LineReader(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  RequireRegularFile(path, "input file");
  impl_->file = gzopen(path.c_str(), "rb");
  if (impl_->file == nullptr) {
    throw IoError("cannot open '" + path + "': " + std::strerror(errno));
  }
  gzbuffer(impl_->file, 1 << 17);
}

LineReader::~LineReader() {
  if (impl_ && impl_->file != nullptr) gzclose(impl_->file);
}

bool LineReader::Next(std::string* line) {
  Impl& s = *impl_;
  for (;;) {
    const std::size_t newline = s.buffer.find('\n', std::max(s.position, s.scanned));
    if (newline != std::string::npos) {
      line->assign(s.buffer, s.position, newline - s.position);
      s.position = newline + 1;
      s.scanned = s.position;
      break;
    }
    s.scanned = s.buffer.size();
    if (s.eof) {
      if (s.position >= s.buffer.size()) return false;
      line->assign(s.buffer, s.position, std::string::npos);
      s.position = s.buffer.size();
      break;
    }
    s.buffer.erase(0, s.position);
    s.scanned -= s.position;
    s.position = 0;
    char chunk[1 << 16];
    const int n = gzread(s.file, chunk, sizeof(chunk));
    if (n < 0) {
      int code = 0;
      const char* message = gzerror(s.file, &code);
      throw ParseError(path_, line_number_ + 1, "", std::string("read error: ") + message);
    }
    if (n == 0) {
      // gzread returns 0 both at the end and on a truncated stream.
      int code = 0;
      const char* message = gzerror(s.file, &code);
      if (code != Z_OK && code != Z_STREAM_END) {
        throw ParseError(
            path_, line_number_ + 1, "", std::string("corrupt or truncated file: ") + message);
      }
      s.eof = true;
    } else {
      s.buffer.append(chunk, static_cast<std::size_t>(n));
    }
  }
  if (!line->empty() && line->back() == '\r') line->pop_back();
  ++line_number_;
  return true;
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

namespace {

[[noreturn]] void ThrowBadNumber(std::string_view token,
                                 const SourceLocation& where,
                                 const std::string& rule) {
  throw ParseError(
      where.path, where.line, where.field, "value '" + std::string(token) + "' " + rule);
}

bool IsInfinityToken(std::string_view t) {
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.remove_prefix(1);
  return t == "inf" || t == "Inf" || t == "INF" || t == "infinity" || t == "Infinity";
}

}  // namespace

double ParseDouble(std::string_view token, const SourceLocation& where, bool allow_infinity) {
  if (token.empty()) ThrowBadNumber(token, where, "is empty, expected a number");
  if (IsInfinityToken(token)) {
    if (!allow_infinity) ThrowBadNumber(token, where, "is infinite, expected a finite number");
    return token[0] == '-' ? -HUGE_VAL : HUGE_VAL;
  }
  std::string_view body = token;
  // from_chars takes no '+'; strip one, but not before another sign ("+-1").
  if (body[0] == '+') {
    body.remove_prefix(1);
    if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
      ThrowBadNumber(token, where, "is not a number");
    }
  }
  double value = 0.0;
  const auto result = std::from_chars(body.data(), body.data() + body.size(), value);
  if (result.ec == std::errc::result_out_of_range) {
    ThrowBadNumber(token, where, "is out of the range of a double");
  }
  if (result.ec != std::errc() || result.ptr != body.data() + body.size()) {
    ThrowBadNumber(token, where, "is not a number");
  }
  if (std::isnan(value)) ThrowBadNumber(token, where, "is NaN, expected a number");
  // from_chars also reads spellings IsInfinityToken does not list ("iNf").
  if (std::isinf(value) && !allow_infinity) {
    ThrowBadNumber(token, where, "is infinite, expected a finite number");
  }
  return value;
}

long long ParseInt(std::string_view token, const SourceLocation& where) {
  if (token.empty()) ThrowBadNumber(token, where, "is empty, expected an integer");
  std::string_view body = token;
  if (body[0] == '+') {
    body.remove_prefix(1);
    if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
      ThrowBadNumber(token, where, "is not an integer");
    }
  }
  long long value = 0;
  const auto result = std::from_chars(body.data(), body.data() + body.size(), value);
  if (result.ec == std::errc::result_out_of_range) {
    ThrowBadNumber(token, where, "is out of the range of a 64-bit integer");
  }
  if (result.ec != std::errc() || result.ptr != body.data() + body.size()) {
    ThrowBadNumber(token, where, "is not an integer");
  }
  return value;
}

void WriteFileAtomically(const std::string& path, std::string_view content) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw IoError("cannot create '" + temp + "': " + std::strerror(errno));
  }
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      ::unlink(temp.c_str());
      throw IoError("cannot write '" + temp + "': " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temp.c_str());
    throw IoError("cannot flush '" + temp + "': " + reason);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temp.c_str());
    throw IoError("cannot rename '" + temp + "' to '" + path + "': " + reason);
  }
  // Make the rename itself durable.
  // The parent folder: "." for "name", "/" for "/name".
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string(".")
                          : slash == 0               ? std::string("/")
                                                     : path.substr(0, slash);
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

}  // namespace bcm
