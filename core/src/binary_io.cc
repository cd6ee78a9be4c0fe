#include "bcm/core/binary_io.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"

namespace bcm::binary_io {

void Writer::U32(std::uint32_t v) {
  for (int i = 0; i < 4; ++i) U8(static_cast<std::uint8_t>(v >> (8 * i)));
}

void Writer::U64(std::uint64_t v) {
  for (int i = 0; i < 8; ++i) U8(static_cast<std::uint8_t>(v >> (8 * i)));
}

void Writer::F64(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  U64(bits);
}

void Writer::String(std::string_view s) {
  U64(s.size());
  out_.append(s.data(), s.size());
}

Reader::Reader(std::string_view bytes, std::string path) : bytes_(bytes), path_(std::move(path)) {}

void Reader::Fail(const std::string& field, const std::string& message) const {
  throw ParseError(path_, 0, field, message + " (at byte " + std::to_string(pos_) + ")");
}

void Reader::Need(std::size_t n, const std::string& field) const {
  if (remaining() < n) Fail(field, "payload ends early: truncated or corrupt file");
}

void Reader::NeedItems(std::uint64_t count,
                       std::size_t item_bytes,
                       const std::string& field) const {
  if (item_bytes > 0 && count > remaining() / item_bytes) {
    Fail(field,
         "count " + std::to_string(count) + " of at least " + std::to_string(item_bytes) +
             " bytes each is more than the " + std::to_string(remaining()) +
             " bytes left can hold: truncated or corrupt file");
  }
}

std::uint8_t Reader::U8(const std::string& field) {
  Need(1, field);
  return static_cast<std::uint8_t>(bytes_[pos_++]);
}

std::uint32_t Reader::U32(const std::string& field) {
  Need(4, field);
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(std::uint8_t(bytes_[pos_++])) << (8 * i);
  return v;
}

std::uint64_t Reader::U64(const std::string& field) {
  Need(8, field);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t(std::uint8_t(bytes_[pos_++])) << (8 * i);
  return v;
}

double Reader::F64(const std::string& field) {
  const std::uint64_t bits = U64(field);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  if (std::isnan(v)) Fail(field, "is NaN");
  return v;
}

double Reader::Finite(const std::string& field) {
  const double v = F64(field);
  if (!std::isfinite(v)) Fail(field, "is not finite");
  return v;
}

double Reader::NonNegative(const std::string& field) {
  const double v = Finite(field);
  if (v < 0) Fail(field, "is negative");
  return v;
}

std::string Reader::String(const std::string& field) {
  const std::uint64_t n = U64(field);
  NeedItems(n, 1, field);
  std::string s(bytes_.substr(pos_, n));
  pos_ += n;
  return s;
}

std::uint32_t Crc32(std::string_view bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - pos, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + pos), static_cast<uInt>(n));
    pos += n;
  }
  return static_cast<std::uint32_t>(crc);
}

namespace {

constexpr std::size_t kMagicSize = 8;
constexpr std::size_t kHeaderSize = kMagicSize + 4 + 8;

}  // namespace

std::string Wrap(const Envelope& envelope, std::string_view payload) {
  Writer w;
  for (char c : envelope.magic) w.U8(static_cast<std::uint8_t>(c));
  w.U32(envelope.version);
  w.U64(payload.size());
  std::string out = std::move(w.str());
  out += payload;
  Writer crc;
  crc.U32(Crc32(payload));
  out += crc.str();
  return out;
}

std::string_view Unwrap(std::string_view file, const std::string& path, const Envelope& envelope) {
  const std::string what(envelope.what);
  if (file.size() < kHeaderSize || file.substr(0, kMagicSize) != envelope.magic) {
    throw ParseError(path,
                     0,
                     "magic",
                     "not a bcm " + what + " (expected the \"" + std::string(envelope.magic) +
                         "\" header, file has " + std::to_string(file.size()) + " bytes)");
  }
  Reader header(file.substr(kMagicSize, kHeaderSize - kMagicSize), path);
  const std::uint32_t version = header.U32("version");
  if (version != envelope.version) {
    throw ParseError(path,
                     0,
                     "version",
                     what + " file version " + std::to_string(version) +
                         ", this build reads version " + std::to_string(envelope.version) +
                         " only");
  }
  const std::uint64_t size = header.U64("payload_size");
  const std::uint64_t available = file.size() - kHeaderSize;
  if (available < 4 || size != available - 4) {
    throw ParseError(path,
                     0,
                     "payload_size",
                     "header announces a " + std::to_string(size) +
                         "-byte payload plus checksum, file holds " + std::to_string(available) +
                         " bytes after the header: truncated or corrupt " + what);
  }
  const std::string_view payload = file.substr(kHeaderSize, size);
  Reader tail(file.substr(kHeaderSize + size), path);
  const std::uint32_t stored = tail.U32("crc32");
  const std::uint32_t actual = Crc32(payload);
  if (stored != actual) {
    std::ostringstream os;
    os << std::hex << "checksum mismatch (stored crc32 0x" << stored << ", content 0x" << actual
       << "): corrupt " << what;
    throw ParseError(path, 0, "crc32", os.str());
  }
  return payload;
}

std::string ReadFile(const std::string& path, const std::string& what) {
  RequireRegularFile(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + what + " '" + path + "' for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw IoError("cannot read " + what + " '" + path + "'");
  return buffer.str();
}

}  // namespace bcm::binary_io
