// `bcm --version` and `tour_guide --version` print the project version of
// CMake's project(VERSION) (passed in as BCM_EXPECTED_VERSION), exit 0 and
// run nothing else; the library's bcm::Version() agrees with its header.
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/version.h"

#include "testing/run_tool.h"

namespace bcm {
namespace {

// "<program> <version>" alone on a line, or followed by " (git <description>)".
void ExpectVersionLine(const std::string& program, const testing::ToolRun& run) {
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(run.err.empty()) << run.err;
  const std::string head = program + " " + BCM_EXPECTED_VERSION;
  ASSERT_EQ(run.out.rfind(head, 0), 0u) << run.out;
  const std::string rest = run.out.substr(head.size());
  if (rest != "\n") {
    EXPECT_EQ(rest.rfind(" (git ", 0), 0u) << run.out;
    EXPECT_EQ(rest.substr(rest.size() - 2), ")\n") << run.out;
  }
  EXPECT_EQ(run.out, VersionLine(program) + "\n");
}

TEST(VersionCli, BcmPrintsTheProjectVersion) {
  ExpectVersionLine("bcm", testing::RunTool(BCM_TOOL_PATH, "--version"));
}

TEST(VersionCli, TourGuidePrintsTheProjectVersion) {
  ExpectVersionLine("tour_guide", testing::RunTool(BCM_TOUR_GUIDE_PATH, "--version"));
}

TEST(VersionCli, LibraryAndHeaderAgree) {
  EXPECT_STREQ(Version(), BCM_EXPECTED_VERSION);
  EXPECT_STREQ(BCM_VERSION_STRING, BCM_EXPECTED_VERSION);
  EXPECT_EQ(std::to_string(BCM_VERSION_MAJOR) + "." + std::to_string(BCM_VERSION_MINOR) + "." +
                std::to_string(BCM_VERSION_PATCH),
            BCM_EXPECTED_VERSION);
}

}  // namespace
}  // namespace bcm
