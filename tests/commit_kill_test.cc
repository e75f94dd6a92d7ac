// A run killed (SIGKILL) at any step of its commit leaves the complete
// earlier output folder or the complete new one, plus at most a clearly
// named leftover that the next run removes. Outputs in several places (a
// report folder and an exported model elsewhere, a trajectory and its
// JSON) are one unit too: after the kill, the next run that writes any one
// of them finds the complete earlier set or the complete new one. The kill
// comes from the test hook IDENT_TEST_KILL_AT_COMMIT_STEP (no ptrace).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "ident/support/internal/atomic_file.h"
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

// The contents of some files, "" for a missing one.
std::vector<std::string> Contents(const std::vector<fs::path>& files) {
  std::vector<std::string> contents;
  for (const fs::path& f : files) {
    contents.push_back(fs::exists(f) ? testing::FileContents(f) : "");
  }
  return contents;
}

// Names starting with a dot in the folders: leftovers.
std::vector<std::string> Leftovers(const std::vector<fs::path>& folders) {
  std::vector<std::string> names;
  for (const fs::path& folder : folders) {
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (name[0] == '.') names.push_back(entry.path().string());
    }
  }
  return names;
}

// Kills `program args` at commit step 1, 2, ... until a run completes.
// Before each run `reset` puts the earlier set in place; after each kill,
// the recovery a next run does starts from `recover_from[k % size]` (the
// members in turn: each must be able to restore the whole set).
void KillAtEveryStep(const std::string& program,
                     const std::string& args,
                     const std::vector<fs::path>& files,
                     const std::vector<fs::path>& folders,
                     const std::function<void()>& reset,
                     const std::vector<std::string>& earlier,
                     const std::vector<std::string>& later,
                     const std::vector<fs::path>& recover_from) {
  ASSERT_NE(earlier, later);
  int step = 1;
  for (;; ++step) {
    ASSERT_LT(step, 30) << "the run never completed";
    reset();
    ASSERT_EQ(Contents(files), earlier);
    setenv("IDENT_TEST_KILL_AT_COMMIT_STEP", std::to_string(step).c_str(), 1);
    const testing::ProgramRun run = testing::RunProgram(program, args);
    unsetenv("IDENT_TEST_KILL_AT_COMMIT_STEP");
    if (run.exit_code == 0) break;
    // The next run writes one of the outputs first: that alone restores a
    // whole set.
    RemoveStaleLeftovers(recover_from[step % recover_from.size()].string());
    const std::vector<std::string> now = Contents(files);
    EXPECT_TRUE(now == earlier || now == later)
        << program << " killed at step " << step
        << ": a mixed set after the recovery";
    // Leftovers are named after the outputs, and go once each is written.
    for (const std::string& leftover : Leftovers(folders)) {
      const std::string name = fs::path(leftover).filename().string();
      bool named = false;
      for (const fs::path& o : recover_from) {
        named |= name.rfind("." + o.filename().string() + ".ident-", 0) == 0;
      }
      EXPECT_TRUE(named) << leftover;
    }
    for (const fs::path& o : recover_from) RemoveStaleLeftovers(o.string());
    EXPECT_EQ(Contents(files), now) << step;
    for (const std::string& leftover : Leftovers(folders)) {
      ADD_FAILURE() << program << " killed at step " << step << ": "
                    << leftover << " left after the next run";
    }
  }
  EXPECT_EQ(Contents(files), later);
  // Steps that really cut the commit: backups, the journal and its pointer,
  // the renames.
  EXPECT_GE(step, 6) << program;
}

TEST(CommitKill, AReportFolderAndAnExportElsewhereAreOneUnit) {
  const fs::path root = testing::UniqueTempPath("commit_kill_export");
  fs::remove_all(root);
  fs::create_directories(root / "reports");
  fs::create_directories(root / "models");
  const fs::path out = root / "reports" / "out",
                 model = root / "models" / "identified.yaml";
  auto args = [&](const std::string& method, const fs::path& o,
                  const fs::path& m) {
    return kLog + " --method " + method + " --decimate 2 -o " + o.string() +
           " --export-model " + m.string();
  };
  const std::vector<fs::path> files = {out / "report.json",
                                       out / "report.html", model};
  ASSERT_EQ(testing::RunProgram("identify", args("wls", out, model)).exit_code,
            0);
  const std::vector<std::string> earlier = Contents(files);
  fs::copy(out, root / "old_out");
  fs::copy(model, root / "old_model.yaml");
  ASSERT_EQ(testing::RunProgram("identify", args("ols", out, model)).exit_code,
            0);
  const std::vector<std::string> later = Contents(files);
  auto reset = [&] {
    fs::remove_all(out);
    fs::copy(root / "old_out", out);
    fs::copy(root / "old_model.yaml", model,
             fs::copy_options::overwrite_existing);
  };
  KillAtEveryStep("identify", args("ols", out, model), files,
                  {root / "reports", root / "models"}, reset, earlier, later,
                  {out, model});
  fs::remove_all(root);
}

TEST(CommitKill, ATrajectoryAndItsJsonAreOneUnit) {
  const fs::path root = testing::UniqueTempPath("commit_kill_excite");
  fs::remove_all(root);
  fs::create_directories(root / "t");
  const fs::path csv = root / "t" / "traj.csv", json = root / "t" / "traj.json";
  auto args = [&](const std::string& seed) {
    return testing::DatasetPath("uarm2/model.yaml") + " --random --seed " +
           seed + " -o " + csv.string();
  };
  const std::vector<fs::path> files = {csv, json};
  ASSERT_EQ(testing::RunProgram("excite", args("1")).exit_code, 0);
  const std::vector<std::string> earlier = Contents(files);
  fs::copy(csv, root / "old.csv");
  fs::copy(json, root / "old.json");
  ASSERT_EQ(testing::RunProgram("excite", args("2")).exit_code, 0);
  const std::vector<std::string> later = Contents(files);
  auto reset = [&] {
    fs::copy(root / "old.csv", csv, fs::copy_options::overwrite_existing);
    fs::copy(root / "old.json", json, fs::copy_options::overwrite_existing);
  };
  KillAtEveryStep("excite", args("2"), files, {root / "t"}, reset, earlier,
                  later, {json, csv});
  fs::remove_all(root);
}

// A reader of a set whose commit a kill cut short (simulate's log.csv and
// log.json) puts it back whole before it reads it, as SQLite's readers
// roll back a hot journal: identify, reading the log after each kill,
// never fits a log whose sidecar is from another run, and leaves the set
// whole.
TEST(CommitKill, AReaderPutsACutShortSetBackBeforeReadingIt) {
  const fs::path root = testing::UniqueTempPath("commit_kill_reader");
  fs::remove_all(root);
  fs::create_directories(root / "s");
  const fs::path csv = root / "s" / "log.csv", json = root / "s" / "log.json";
  const std::string model = testing::DatasetPath("puma560/model.yaml");
  auto args = [&](const std::string& seed) {
    return model + " " + testing::DatasetPath("puma560/trajectory.csv") +
           " --tau-noise 0.5 --seed " + seed + " -o " + csv.string();
  };
  const std::vector<fs::path> files = {csv, json};
  ASSERT_EQ(testing::RunProgram("simulate", args("1")).exit_code, 0);
  const std::vector<std::string> earlier = Contents(files);
  fs::copy(csv, root / "old.csv");
  fs::copy(json, root / "old.json");
  ASSERT_EQ(testing::RunProgram("simulate", args("2")).exit_code, 0);
  const std::vector<std::string> later = Contents(files);
  ASSERT_NE(earlier, later);
  int step = 1;
  for (;; ++step) {
    ASSERT_LT(step, 30) << "the run never completed";
    fs::copy(root / "old.csv", csv, fs::copy_options::overwrite_existing);
    fs::copy(root / "old.json", json, fs::copy_options::overwrite_existing);
    setenv("IDENT_TEST_KILL_AT_COMMIT_STEP", std::to_string(step).c_str(), 1);
    const testing::ProgramRun run = testing::RunProgram("simulate", args("2"));
    unsetenv("IDENT_TEST_KILL_AT_COMMIT_STEP");
    if (run.exit_code == 0) break;
    const testing::ProgramRun read = testing::RunProgram(
        "identify", csv.string() + " --json -o " + (root / "r").string());
    EXPECT_EQ(read.exit_code, 0) << step << ": " << read.err;
    const std::vector<std::string> now = Contents(files);
    EXPECT_TRUE(now == earlier || now == later)
        << "simulate killed at step " << step
        << ": identify read a mixed set";
    // (The dead writer's temporary files and backups, hidden, go with the
    // next run that writes the set.)
  }
  EXPECT_GE(step, 6);
  fs::remove_all(root);
}

}  // namespace
}  // namespace ident
