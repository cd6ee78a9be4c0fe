// Little-endian binary encoding shared by the library's binary file formats
// (the cognitive map, the saved SLAM map): a writer and a bounds-checked
// reader of fixed-width fields, and the file envelope every such format uses:
//
//   magic (8 bytes) | version (u32) | payload size (u64) | payload | crc32 (u32)
//
// with the CRC32 (zlib) of the payload. Every reader failure is a ParseError
// naming the file, the field and the rule.
//
// Private to the library: this header is not installed and no public header
// includes it. Modules that read or write binary formats link the CMake
// target bcm_core_binary_io.
//
//   constexpr bcm::binary_io::Envelope kEnvelope{"BCMSLAM1", 1, "SLAM map"};
//   bcm::binary_io::Writer w;
//   w.U32(n);
//   const std::string file = bcm::binary_io::Wrap(kEnvelope, w.str());
//   const std::string_view payload = bcm::binary_io::Unwrap(file, path, kEnvelope);
//   bcm::binary_io::Reader r(payload, path);
//   const std::uint32_t again = r.U32("count");
#ifndef BCM_CORE_BINARY_IO_H_
#define BCM_CORE_BINARY_IO_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace bcm::binary_io {

class Writer {
 public:
  void U8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(std::uint32_t v);
  void U64(std::uint64_t v);
  void I32(int v) { U32(static_cast<std::uint32_t>(v)); }
  void I64(std::int64_t v) { U64(static_cast<std::uint64_t>(v)); }
  void F64(double v);
  // A u64 length, then the bytes.
  void String(std::string_view s);
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  // `bytes` must outlive the reader; `path` names the file in errors.
  Reader(std::string_view bytes, std::string path);

  // Throws ParseError(path, 0, field, message + " (at byte N)").
  [[noreturn]] void Fail(const std::string& field, const std::string& message) const;
  // Fails unless n more bytes are left.
  void Need(std::size_t n, const std::string& field) const;
  // Fails unless `count` items of at least `item_bytes` each fit in the
  // bytes left: the check before allocating for a count read from a file.
  void NeedItems(std::uint64_t count, std::size_t item_bytes, const std::string& field) const;

  std::uint8_t U8(const std::string& field);
  std::uint32_t U32(const std::string& field);
  std::uint64_t U64(const std::string& field);
  int I32(const std::string& field) { return static_cast<int>(U32(field)); }
  std::int64_t I64(const std::string& field) { return static_cast<std::int64_t>(U64(field)); }
  // Fails for NaN.
  double F64(const std::string& field);
  // Fails unless finite.
  double Finite(const std::string& field);
  // Fails unless finite and >= 0.
  double NonNegative(const std::string& field);
  // A u64 length (checked against the bytes left), then the bytes.
  std::string String(const std::string& field);

  std::size_t remaining() const { return bytes_.size() - pos_; }
  bool done() const { return pos_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::string path_;
  std::size_t pos_ = 0;
};

// The CRC32 (zlib's) of `bytes`.
std::uint32_t Crc32(std::string_view bytes);

// What a format's envelope must hold, and the name of the format in errors
// ("cognitive map": "not a bcm cognitive map", "truncated or corrupt
// cognitive map").
struct Envelope {
  std::string_view magic;  // 8 bytes
  std::uint32_t version = 0;
  std::string_view what;
};

// magic | version | payload size | payload | crc32 of the payload.
std::string Wrap(const Envelope& envelope, std::string_view payload);

// The payload of `file`, after checking, in this order, the magic (field
// "magic"), the version ("version"), that the announced payload size is what
// the file holds ("payload_size") and the checksum ("crc32"); each failure
// is a ParseError naming `path`. The view points into `file`.
std::string_view Unwrap(std::string_view file, const std::string& path, const Envelope& envelope);

// The whole content of a regular file; IoError / InputError (RequireRegularFile)
// naming `what` if it cannot be read.
std::string ReadFile(const std::string& path, const std::string& what);

}  // namespace bcm::binary_io

#endif  // BCM_CORE_BINARY_IO_H_
