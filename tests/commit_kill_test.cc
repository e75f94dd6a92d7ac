// A run killed (SIGKILL) at any step of its commit leaves the complete
// earlier output folder or the complete new one, plus at most a clearly
// named leftover that the next run removes. The kill comes from the test
// hook IDENT_TEST_KILL_AT_COMMIT_STEP (no ptrace).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tests/test_support.h"

namespace ident {
namespace {

namespace fs = std::filesystem;

const std::string kLog = std::string(IDENT_DATASETS_DIR) + "/uarm2/log.csv";

std::string Identify(const fs::path& out, const std::string& method) {
  return kLog + " --method " + method + " -o " + out.string();
}

// The report pair of a folder, or "" for a missing file.
std::pair<std::string, std::string> Reports(const fs::path& dir) {
  auto read = [](const fs::path& p) {
    return fs::exists(p) ? testing::FileContents(p) : std::string();
  };
  return {read(dir / "report.json"), read(dir / "report.html")};
}

TEST(CommitKill, EveryStepLeavesTheEarlierOrTheNewFolder) {
  const fs::path root = testing::UniqueTempPath("commit_kill");
  fs::remove_all(root);
  fs::create_directories(root);
  // The two complete sets: the earlier run (WLS) and the new one (OLS).
  ASSERT_EQ(testing::RunProgram("identify", Identify(root / "old", "wls"))
                .exit_code,
            0);
  ASSERT_EQ(testing::RunProgram("identify", Identify(root / "new", "ols"))
                .exit_code,
            0);
  const auto earlier = Reports(root / "old"), later = Reports(root / "new");
  ASSERT_NE(earlier.first, later.first);
  int kills = 0;
  for (int step = 1; step <= 6; ++step) {
    const fs::path out = root / ("out" + std::to_string(step));
    fs::copy(root / "old", out);
    std::ofstream(out / "notes.txt") << "the user's own file\n";
    setenv("IDENT_TEST_KILL_AT_COMMIT_STEP", std::to_string(step).c_str(), 1);
    const testing::ProgramRun run =
        testing::RunProgram("identify", Identify(out, "ols"));
    unsetenv("IDENT_TEST_KILL_AT_COMMIT_STEP");
    kills += run.exit_code != 0;
    const auto now = Reports(out);
    EXPECT_TRUE(now == earlier || now == later)
        << "step " << step << ": a mixed or missing set";
    EXPECT_EQ(testing::FileContents(out / "notes.txt"),
              "the user's own file\n")
        << "step " << step;
    // Leftovers are named after the folder, and the next run removes them.
    for (const auto& entry : fs::directory_iterator(root)) {
      const std::string name = entry.path().filename().string();
      if (name[0] != '.') continue;
      EXPECT_EQ(name.rfind("." + out.filename().string() + ".ident-", 0), 0u)
          << name;
    }
    ASSERT_EQ(testing::RunProgram("identify", Identify(out, "wls")).exit_code,
              0);
    EXPECT_EQ(Reports(out), earlier);
    for (const auto& entry : fs::directory_iterator(root)) {
      EXPECT_NE(entry.path().filename().string()[0], '.')
          << entry.path() << " left after the next run";
    }
  }
  // The hook did kill: the exchange and the removal of the earlier folder
  // are steps 1 and 2; past them the run completes.
  EXPECT_GE(kills, 2);
  EXPECT_LT(kills, 6);
  fs::remove_all(root);
}

}  // namespace
}  // namespace ident
