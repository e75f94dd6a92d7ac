// The corpus of malformed inputs in tests/bad_inputs/: each folder holds the
// inputs, `command` (an executable and its arguments, with {case} for the
// folder, {datasets} for datasets/ and {out} for a fresh output folder) and
// `expected` (the exit code, then the one line on stderr). Every case runs
// through the real executable, into an output folder that already holds
// earlier outputs: they must survive untouched, with nothing added.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace ident {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus =
    fs::path(IDENT_DATASETS_DIR).parent_path() / "tests" / "bad_inputs";

std::vector<std::string> CaseNames() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(kCorpus)) {
    if (entry.is_directory()) names.push_back(entry.path().filename());
  }
  std::sort(names.begin(), names.end());
  return names;
}

void Replace(std::string* text,
             const std::string& from,
             const std::string& to) {
  for (std::size_t at = text->find(from); at != std::string::npos;
       at = text->find(from, at + to.size())) {
    text->replace(at, from.size(), to);
  }
}

// The earlier outputs a failed run must not replace.
const char* const kEarlierOutputs[] = {"traj.csv",
                                       "traj.json",
                                       "log.csv",
                                       "log.json",
                                       "report.json",
                                       "report.html"};

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, GivesItsOneLineErrorAndWritesNothing) {
  const fs::path dir = kCorpus / GetParam();
  const fs::path out = testing::UniqueTempPath("bad_input_" + GetParam());
  fs::remove_all(out);
  fs::create_directories(out);
  for (const char* name : kEarlierOutputs) {
    std::ofstream(out / name) << "earlier " << name << "\n";
  }
  const std::vector<std::string> out_before = testing::ListFolder(out);
  const std::vector<std::string> case_before = testing::ListFolder(dir);

  auto substitute = [&](std::string text) {
    Replace(&text, "{case}", dir.string());
    Replace(&text, "{datasets}", IDENT_DATASETS_DIR);
    Replace(&text, "{out}", out.string());
    return text;
  };
  std::string command = testing::FileContents(dir / "command");
  command = substitute(command.substr(0, command.find('\n')));
  std::istringstream expected(testing::FileContents(dir / "expected"));
  int expected_exit = -1;
  std::string expected_line;
  expected >> expected_exit;
  expected.ignore(1);
  std::getline(expected, expected_line);
  expected_line = substitute(expected_line);

  const std::size_t space = command.find(' ');
  const testing::ProgramRun run =
      testing::RunProgram(command.substr(0, space), command.substr(space + 1));
  EXPECT_EQ(run.exit_code, expected_exit) << run.err;
  EXPECT_EQ(run.err, expected_line + "\n");
  EXPECT_EQ(testing::ListFolder(out), out_before);
  for (const char* name : kEarlierOutputs) {
    EXPECT_EQ(testing::FileContents(out / name),
              std::string("earlier ") + name + "\n");
  }
  EXPECT_EQ(testing::ListFolder(dir), case_before);
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Corpus,
                         BadInput,
                         ::testing::ValuesIn(CaseNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

// The corpus as of 2026-12-23: a case folder lost (or a directory listing
// that finds few) fails here, not silently.
TEST(BadInputCorpus, HoldsEveryCaseItHad) {
  EXPECT_GE(CaseNames().size(), 180u);
}

}  // namespace
}  // namespace ident
