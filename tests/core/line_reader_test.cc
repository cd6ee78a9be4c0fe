#include "bcm/core/line_reader.h"

#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> ReadAllLines(const std::string& path) {
  LineReader reader(path);
  std::vector<std::string> lines;
  std::string line;
  while (reader.Next(&line)) {
    lines.push_back(line);
    EXPECT_EQ(reader.line_number(), lines.size());
  }
  return lines;
}

std::string WriteGzip(const std::string& name, const std::string& content) {
  const std::string path = testing::TempDir() + "/" + name;
  gzFile file = gzopen(path.c_str(), "wb");
  EXPECT_NE(file, nullptr);
  EXPECT_EQ(gzwrite(file, content.data(), static_cast<unsigned>(content.size())),
            static_cast<int>(content.size()));
  EXPECT_EQ(gzclose(file), Z_OK);
  return path;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Text long enough that gzip output spans several deflate blocks' worth of
// bytes and the reader needs more than one 64 KiB chunk.
std::string ManyLines(int count) {
  std::string text;
  for (int i = 1; i <= count; ++i) {
    text += "line " + std::to_string(i) + " 0.125 -3e2 " + std::to_string(i * 7919 % 10007) + "\n";
  }
  return text;
}

TEST(LineReader, ReadsPlainFileLinesWithNumbers) {
  const std::string path = testing::WriteTempFile("plain.txt", "first\n\nthird line\n");
  LineReader reader(path);
  EXPECT_EQ(reader.path(), path);
  EXPECT_EQ(reader.line_number(), 0u);
  std::string line;
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "first");
  EXPECT_EQ(reader.line_number(), 1u);
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "");
  EXPECT_EQ(reader.line_number(), 2u);
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "third line");
  EXPECT_EQ(reader.line_number(), 3u);
  EXPECT_FALSE(reader.Next(&line));
  EXPECT_FALSE(reader.Next(&line));  // stays at the end
  EXPECT_EQ(reader.line_number(), 3u);
}

TEST(LineReader, WhereNamesPathLineAndField) {
  const std::string path = testing::WriteTempFile("where.txt", "a\nb\n");
  LineReader reader(path);
  std::string line;
  ASSERT_TRUE(reader.Next(&line));
  ASSERT_TRUE(reader.Next(&line));
  const SourceLocation where = reader.Where("range_m");
  EXPECT_EQ(where.path, path);
  EXPECT_EQ(where.line, 2u);
  EXPECT_EQ(where.field, "range_m");
  EXPECT_EQ(reader.Where().field, "");
}

TEST(LineReader, StripsCarriageReturnOfCrlfLines) {
  const std::string path = testing::WriteTempFile("crlf.txt", "a b\r\n\r\nc\r\n");
  EXPECT_EQ(ReadAllLines(path), (std::vector<std::string>{"a b", "", "c"}));
}

TEST(LineReader, ReturnsLastLineWithoutTrailingNewline) {
  const std::string path = testing::WriteTempFile("no_newline.txt", "one\ntwo");
  EXPECT_EQ(ReadAllLines(path), (std::vector<std::string>{"one", "two"}));
  const std::string crlf = testing::WriteTempFile("no_newline_crlf.txt", "one\r\ntwo\r");
  EXPECT_EQ(ReadAllLines(crlf), (std::vector<std::string>{"one", "two"}));
}

TEST(LineReader, EmptyFileHasNoLines) {
  const std::string path = testing::WriteTempFile("empty.txt", "");
  LineReader reader(path);
  std::string line = "untouched";
  EXPECT_FALSE(reader.Next(&line));
  EXPECT_EQ(reader.line_number(), 0u);
}

TEST(LineReader, ReadsLinesLongerThanOneChunk) {
  const std::string long_line(200000, 'x');
  const std::string path = testing::WriteTempFile("long.txt", "a\n" + long_line + "\nb\n");
  const auto lines = ReadAllLines(path);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], long_line);
  EXPECT_EQ(lines[2], "b");
}

// Lines ending on, before and after the 64 KiB chunk boundaries, long and
// short in turn: each is returned whole (the reader searches the pending
// bytes once, remembering how far it looked).
TEST(LineReader, LinesAcrossChunkBoundariesComeBackWhole) {
  std::vector<std::string> expected = {std::string(65535, 'a'),
                                       std::string(131071, 'b'),
                                       "",
                                       "c",
                                       std::string(65536, 'd'),
                                       std::string(3, 'e'),
                                       std::string(200001, 'f'),
                                       "last"};
  std::string text;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    text += expected[i];
    if (i + 1 < expected.size()) text += "\n";
  }
  const std::string path = testing::WriteTempFile("boundaries.txt", text);
  EXPECT_EQ(ReadAllLines(path), expected);
}

TEST(LineReader, ReadsGzipFileDetectedFromContent) {
  const std::string text = ManyLines(20000);
  // The name says nothing: gzip is recognised by its magic bytes.
  const std::string path = WriteGzip("compressed.dat", text);
  ASSERT_NE(ReadBytes(path).substr(0, 2), text.substr(0, 2));  // really compressed
  const auto lines = ReadAllLines(path);
  ASSERT_EQ(lines.size(), 20000u);
  EXPECT_EQ(lines.front(), "line 1 0.125 -3e2 7919");
  EXPECT_EQ(lines.back(), "line 20000 0.125 -3e2 " + std::to_string(20000 * 7919 % 10007));
  // Same lines as the plain file.
  EXPECT_EQ(lines, ReadAllLines(testing::WriteTempFile("plain.txt", text)));
}

TEST(LineReader, GzipCrlfAndMissingNewline) {
  const std::string path = WriteGzip("crlf.gz", "x 1\r\ny 2\r\nz 3");
  EXPECT_EQ(ReadAllLines(path), (std::vector<std::string>{"x 1", "y 2", "z 3"}));
}

TEST(LineReader, TruncatedGzipIsParseError) {
  const std::string full = ReadBytes(WriteGzip("full.gz", ManyLines(20000)));
  ASSERT_GT(full.size(), 1000u);
  // Cut inside the deflate data, and just before the 8-byte CRC/size trailer.
  for (const std::size_t keep : {full.size() / 2, full.size() - 4}) {
    SCOPED_TRACE("kept " + std::to_string(keep) + " of " + std::to_string(full.size()) + " bytes");
    const std::string path =
        testing::WriteTempFile("cut" + std::to_string(keep) + ".gz", full.substr(0, keep));
    LineReader reader(path);
    std::string line;
    std::size_t lines = 0;
    try {
      while (reader.Next(&line)) ++lines;
      ADD_FAILURE() << "a truncated gzip file read to the end without error";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_EQ(e.line(), lines + 1);
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(e.message().find("truncated"), std::string::npos) << e.what();
    }
    // Cut in the trailer, every line is there but the stream still fails.
    if (keep == full.size() / 2) {
      EXPECT_LT(lines, 20000u);
    }
  }
}

TEST(LineReader, CorruptGzipIsParseError) {
  std::string bytes = ReadBytes(WriteGzip("good.gz", ManyLines(2000)));
  // Flip bytes of the stored CRC-32 (the trailer's first four bytes).
  for (std::size_t i = bytes.size() - 8; i < bytes.size() - 4; ++i) bytes[i] = ~bytes[i];
  const std::string path = testing::WriteTempFile("bad_crc.gz", bytes);
  LineReader reader(path);
  std::string line;
  EXPECT_THROW(
      {
        while (reader.Next(&line)) {
        }
      },
      ParseError);
}

TEST(LineReader, MissingFileIsInputErrorNamingPath) {
  const std::string path = testing::TempDir() + "/does_not_exist.log";
  try {
    LineReader reader(path);
    FAIL() << "opened a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
}

TEST(LineReader, DirectoryIsInputErrorNamingPath) {
  const std::string path = testing::TempDir();
  try {
    LineReader reader(path);
    FAIL() << "opened a directory";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
}

TEST(LineReader, EmptyPathIsInputError) { EXPECT_THROW(LineReader(""), InputError); }

TEST(RequireRegularFile, AcceptsFileAndSymlinkRejectsOthers) {
  const std::string file = testing::WriteTempFile("regular.txt", "x");
  EXPECT_NO_THROW(RequireRegularFile(file, "relations file"));
  const std::string link = testing::TempDir() + "/link.txt";
  ASSERT_EQ(::symlink(file.c_str(), link.c_str()), 0);
  EXPECT_NO_THROW(RequireRegularFile(link, "relations file"));
  try {
    RequireRegularFile(testing::TempDir(), "relations file");
    FAIL() << "accepted a directory";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("relations file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RequireRegularFile("/dev/null", "relations file"), InputError);
}

TEST(LineReader, ReadsRealIntelGzipLog) {
  const std::string path = testing::SharedData("slam/radish/intel-corrected.log.gz");
  LineReader reader(path);
  std::string line;
  std::size_t lines = 0;
  std::size_t flaser = 0;
  std::size_t odom = 0;
  while (reader.Next(&line)) {
    ++lines;
    ASSERT_EQ(line.find('\n'), std::string::npos);
    ASSERT_TRUE(line.empty() || line.back() != '\r');
    if (line.rfind("FLASER ", 0) == 0) {
      ++flaser;
      // A FLASER line: the keyword, the beam count, then 180 ranges.
      const auto tokens = SplitWhitespace(line);
      ASSERT_GT(tokens.size(), 182u);
      ASSERT_EQ(ParseInt(tokens[1], reader.Where("num_readings")), 180);
      for (int i = 2; i < 182; ++i) {
        const double range_m = ParseDouble(tokens[i], reader.Where("range"));
        ASSERT_GE(range_m, 0.0) << "line " << reader.line_number();
      }
    }
    if (line.rfind("ODOM ", 0) == 0) ++odom;
  }
  EXPECT_EQ(flaser, 910u);  // the data README: intel has 910 scans
  EXPECT_GT(odom, 0u);
  EXPECT_EQ(lines, 15456u);  // zcat | wc -l (the file ends in a newline)
  EXPECT_EQ(reader.line_number(), lines);
}

TEST(SplitWhitespace, SplitsOnSpacesAndTabs) {
  EXPECT_EQ(SplitWhitespace("  a\tbb  \t c  "), (std::vector<std::string_view>{"a", "bb", "c"}));
  EXPECT_TRUE(SplitWhitespace("").empty());
  EXPECT_TRUE(SplitWhitespace(" \t  ").empty());
  EXPECT_EQ(SplitWhitespace("single"), (std::vector<std::string_view>{"single"}));
  // Other characters (a comma, a CR) belong to the tokens.
  EXPECT_EQ(SplitWhitespace("1,2 3\r"), (std::vector<std::string_view>{"1,2", "3\r"}));
}

TEST(SplitWhitespace, ViewsPointIntoTheLine) {
  const std::string line = "x  yz";
  const auto tokens = SplitWhitespace(line);
  ASSERT_EQ(tokens.size(), 2u);
  EXPECT_EQ(tokens[1].data(), line.data() + 3);
}

const SourceLocation kWhere{"scan.log", 12, "range_m"};

TEST(ParseDouble, AcceptsNumbers) {
  EXPECT_DOUBLE_EQ(ParseDouble("1e-3", kWhere), 1e-3);
  EXPECT_DOUBLE_EQ(ParseDouble("+2", kWhere), 2.0);
  EXPECT_DOUBLE_EQ(ParseDouble("-0.5", kWhere), -0.5);
  EXPECT_DOUBLE_EQ(ParseDouble("42", kWhere), 42.0);
  EXPECT_DOUBLE_EQ(ParseDouble(".25", kWhere), 0.25);
  EXPECT_DOUBLE_EQ(ParseDouble("3.", kWhere), 3.0);
  EXPECT_DOUBLE_EQ(ParseDouble("-1.5E+2", kWhere), -150.0);
  EXPECT_DOUBLE_EQ(ParseDouble("1.7976931348623157e308", kWhere), 1.7976931348623157e308);
}

void ExpectBadDouble(std::string_view token, const std::string& rule, bool allow_infinity = false) {
  SCOPED_TRACE("token '" + std::string(token) + "'");
  try {
    ParseDouble(token, kWhere, allow_infinity);
    ADD_FAILURE() << "accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), "scan.log");
    EXPECT_EQ(e.line(), 12u);
    EXPECT_EQ(e.field(), "range_m");
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("scan.log:12: field 'range_m': ", 0), 0u) << what;
    EXPECT_NE(what.find("'" + std::string(token) + "'"), std::string::npos) << what;
    EXPECT_NE(what.find(rule), std::string::npos) << what;
  }
}

TEST(ParseDouble, RejectsNonNumbersWithLocation) {
  ExpectBadDouble("", "empty");
  ExpectBadDouble("abc", "not a number");
  ExpectBadDouble("1.2.3", "not a number");
  ExpectBadDouble("1,5", "not a number");
  ExpectBadDouble(" 1", "not a number");
  ExpectBadDouble("1 ", "not a number");
  ExpectBadDouble("+", "not a number");
  ExpectBadDouble("-", "not a number");
  ExpectBadDouble("+-1", "not a number");
  ExpectBadDouble("++1", "not a number");
  ExpectBadDouble("0x10", "not a number");
  ExpectBadDouble("1e", "not a number");
}

TEST(ParseDouble, RejectsNanAlways) {
  ExpectBadDouble("nan", "NaN");
  ExpectBadDouble("NaN", "NaN");
  ExpectBadDouble("-nan", "NaN");
  ExpectBadDouble("nan", "NaN", /*allow_infinity=*/true);
}

TEST(ParseDouble, RejectsInfinityUnlessAllowed) {
  for (const char* token : {"inf", "-inf", "+inf", "Infinity", "INF", "iNf", "-INFINITY"}) {
    ExpectBadDouble(token, "infinite");
  }
  EXPECT_EQ(ParseDouble("inf", kWhere, true), HUGE_VAL);
  EXPECT_EQ(ParseDouble("+inf", kWhere, true), HUGE_VAL);
  EXPECT_EQ(ParseDouble("-inf", kWhere, true), -HUGE_VAL);
  EXPECT_EQ(ParseDouble("iNf", kWhere, true), HUGE_VAL);
}

TEST(ParseDouble, RejectsOutOfRange) {
  ExpectBadDouble("1e999", "out of the range");
  ExpectBadDouble("-1e999", "out of the range");
  // Out of range stays an error even when infinity is allowed: it is not
  // an infinity written as such.
  ExpectBadDouble("1e999", "out of the range", /*allow_infinity=*/true);
}

TEST(ParseInt, AcceptsIntegers) {
  EXPECT_EQ(ParseInt("0", kWhere), 0);
  EXPECT_EQ(ParseInt("+2", kWhere), 2);
  EXPECT_EQ(ParseInt("-17", kWhere), -17);
  EXPECT_EQ(ParseInt("9223372036854775807", kWhere), 9223372036854775807LL);
}

void ExpectBadInt(std::string_view token, const std::string& rule) {
  SCOPED_TRACE("token '" + std::string(token) + "'");
  try {
    ParseInt(token, kWhere);
    ADD_FAILURE() << "accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), "scan.log");
    EXPECT_EQ(e.line(), 12u);
    EXPECT_EQ(e.field(), "range_m");
    EXPECT_NE(std::string(e.what()).find("'" + std::string(token) + "'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(rule), std::string::npos) << e.what();
  }
}

TEST(ParseInt, RejectsNonIntegersWithLocation) {
  ExpectBadInt("", "empty");
  ExpectBadInt("abc", "not an integer");
  ExpectBadInt("1.2.3", "not an integer");
  ExpectBadInt("1.0", "not an integer");
  ExpectBadInt("1e-3", "not an integer");
  ExpectBadInt("nan", "not an integer");
  ExpectBadInt("inf", "not an integer");
  ExpectBadInt("+-1", "not an integer");
  ExpectBadInt("12 ", "not an integer");
  ExpectBadInt("9223372036854775808", "out of the range");
}

TEST(ParseError, FormatsPathLineField) {
  const ParseError with_all("a.log", 3, "t", "goes backwards");
  EXPECT_STREQ(with_all.what(), "a.log:3: field 't': goes backwards");
  EXPECT_EQ(with_all.message(), "goes backwards");
  const ParseError whole_file("a.log", 0, "", "is empty");
  EXPECT_STREQ(whole_file.what(), "a.log: is empty");
  EXPECT_EQ(whole_file.line(), 0u);
  // A ParseError is an InputError is a std::invalid_argument.
  EXPECT_THROW(throw ParseError("a", 1, "", "m"), std::invalid_argument);
}

TEST(BcmCheck, ThrowsInvariantErrorWithSourceLine) {
  const int line = __LINE__ + 2;
  try {
    BCM_CHECK(1 + 1 == 3,
              "arithmetic is "
                  << "broken");
    FAIL() << "BCM_CHECK did not throw";
  } catch (const InvariantError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("line_reader_test.cc:" + std::to_string(line)), std::string::npos) << what;
    EXPECT_NE(what.find("1 + 1 == 3"), std::string::npos) << what;
    EXPECT_NE(what.find("arithmetic is broken"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(BCM_CHECK(true, ""));
}

std::vector<std::string> FolderEntries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(WriteFileAtomically, WritesAndReplacesLeavingNoTempFile) {
  const std::string dir = testing::TempDir();
  const std::string path = dir + "/out.txt";
  WriteFileAtomically(path, "first version\n");
  EXPECT_EQ(ReadBytes(path), "first version\n");
  WriteFileAtomically(path, std::string("second\0binary", 13));
  EXPECT_EQ(ReadBytes(path), std::string("second\0binary", 13));
  WriteFileAtomically(path, "");
  EXPECT_EQ(ReadBytes(path), "");
  EXPECT_EQ(FolderEntries(dir), (std::vector<std::string>{"out.txt"}));
}

TEST(WriteFileAtomically, RelativePathWritesIntoCurrentFolder) {
  const fs::path old_cwd = fs::current_path();
  fs::current_path(testing::TempDir());
  WriteFileAtomically("relative.txt", "here");
  fs::current_path(old_cwd);
  EXPECT_EQ(ReadBytes(testing::TempDir() + "/relative.txt"), "here");
  EXPECT_EQ(FolderEntries(testing::TempDir()), (std::vector<std::string>{"relative.txt"}));
}

TEST(WriteFileAtomically, MissingFolderIsIoErrorLeavingNothing) {
  const std::string dir = testing::TempDir();
  const std::string path = dir + "/no_such_folder/out.txt";
  try {
    WriteFileAtomically(path, "content");
    FAIL() << "wrote into a missing folder";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_TRUE(FolderEntries(dir).empty());
}

TEST(WriteFileAtomically, OverADirectoryIsIoErrorLeavingItIntact) {
  const std::string dir = testing::TempDir();
  const std::string target = dir + "/a_folder";
  fs::create_directory(target);
  EXPECT_THROW(WriteFileAtomically(target, "content"), IoError);
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(FolderEntries(dir), (std::vector<std::string>{"a_folder"}));
}

}  // namespace
}  // namespace bcm
