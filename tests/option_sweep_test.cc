// Every numeric option of the four executables, found in their own --help
// (so that an option added later is swept too), given the values a
// hostile or careless user gives: each run ends within 10 s and 600 MB of
// address space, with exit 0 or one error line that names the option.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace ident {
namespace {

struct Sweep {
  const char* program;
  const char* base_args;  // a quick run that works: {out} a fresh folder
};

const Sweep kSweeps[] = {
    {"robot", "{datasets}/uarm2/model.yaml"},
    {"excite", "{datasets}/uarm2/model.yaml --random -o {out}/t.csv"},
    {"simulate",
     "{datasets}/uarm2/model.yaml {datasets}/uarm2/trajectory.csv -o "
     "{out}/log.csv"},
    {"identify", "{datasets}/uarm2/log.csv -o {out}/report"},
};

// Numbers inside a text option's value: {v} stands for the swept value.
struct TextWithNumbers {
  const char* program;
  const char* option;
  const char* value;
};
const TextWithNumbers kTextsWithNumbers[] = {
    {"identify", "--savitzky-golay", "{v},3"},
    {"identify", "--savitzky-golay", "9,{v}"},
};

const char* const kValues[] = {"nan",   "inf",    "-inf",  "0",
                               "-0",    "-1",     "1e-300", "1e300",
                               "9223372036854775808"};

std::string Program(const std::string& name) {
  return std::string(IDENT_BINARY_DIR) + "/ident/" + name;
}

// Options whose value is a number (or numbers), from CLI11's help lines
// "  --rate FLOAT  ..." and "  -o,--x INT ...".
std::vector<std::string> NumericOptions(const std::string& program) {
  const std::string help_path = testing::UniqueTempPath("sweep_help.txt");
  std::system((Program(program) + " --help > " + help_path).c_str());
  std::istringstream help(testing::FileContents(help_path));
  std::filesystem::remove(help_path);
  const std::regex line(R"(^\s+(?:-\w,)?(--[\w-]+) (FLOAT|INT|UINT|NUMBER)\b)");
  std::vector<std::string> options;
  std::smatch m;
  for (std::string text; std::getline(help, text);) {
    if (std::regex_search(text, m, line)) options.push_back(m[1]);
  }
  return options;
}

struct Outcome {
  int exit_code = 0;
  double seconds = 0;
  std::vector<std::string> err_lines;  // without progress lines
};

Outcome RunBounded(const std::string& program, const std::string& args) {
  const std::string err_path = testing::UniqueTempPath("sweep_err.txt");
  // Under AddressSanitizer a program reserves terabytes of address space
  // for its shadow memory: no address-space limit there.
#ifdef IDENT_UNDER_SANITIZERS
  const std::string limit = "";
#else
  const std::string limit = "ulimit -v 600000; ";
#endif
  const std::string command = "bash -c '" + limit + "exec timeout 10 " +
                              Program(program) + " " + args + "' >/dev/null 2>" +
                              err_path;
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  Outcome o;
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                            start)
                  .count();
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::istringstream err(testing::FileContents(err_path));
  std::filesystem::remove(err_path);
  const std::regex progress(R"(^\w+: (restart \d|infeasible: trying))");
  for (std::string line; std::getline(err, line);) {
    if (!std::regex_search(line, progress)) o.err_lines.push_back(line);
  }
  return o;
}

class OptionSweep : public ::testing::TestWithParam<Sweep> {};

TEST_P(OptionSweep, EveryNumericOptionIsAnsweredQuicklyAndByName) {
  const Sweep& sweep = GetParam();
  std::vector<std::pair<std::string, std::string>> options;  // option, value
  for (const std::string& option : NumericOptions(sweep.program)) {
    options.push_back({option, "{v}"});
  }
  // The help must have been read: each executable has several.
  ASSERT_GE(options.size(), 4u) << sweep.program;
  for (const TextWithNumbers& t : kTextsWithNumbers) {
    if (t.program == std::string(sweep.program)) {
      options.push_back({t.option, t.value});
    }
  }
  const std::string thousand_digits(1000, '7');
  std::vector<std::string> values(std::begin(kValues), std::end(kValues));
  values.push_back(thousand_digits);
  const std::string out = testing::UniqueTempPath("sweep_out");
  int runs = 0;
  for (const auto& [option, pattern] : options) {
    for (const std::string& number : values) {
      std::string value = pattern;
      value.replace(value.find("{v}"), 3, number);
      std::filesystem::remove_all(out);
      std::filesystem::create_directories(out);
      std::string args = sweep.base_args;
      for (const auto& [from, to] :
           {std::pair<std::string, std::string>{"{datasets}",
                                                IDENT_DATASETS_DIR},
            {"{out}", out}}) {
        for (size_t at; (at = args.find(from)) != std::string::npos;) {
          args.replace(at, from.size(), to);
        }
      }
      const Outcome o = RunBounded(sweep.program, args + " " + option + "=" + value);
      ++runs;
      const std::string what = std::string(sweep.program) + " " + option +
                               "=" + value.substr(0, 24);
      EXPECT_NE(o.exit_code, 124) << what << ": over 10 s";
      EXPECT_LT(o.seconds, 10.0) << what;
      if (o.exit_code == 0) continue;
      EXPECT_TRUE(o.exit_code == 1 || o.exit_code == 2)
          << what << ": exit " << o.exit_code;
      ASSERT_EQ(o.err_lines.size(), 1u)
          << what << ": " << ::testing::PrintToString(o.err_lines);
      EXPECT_THAT(o.err_lines[0], ::testing::HasSubstr(option)) << what;
    }
  }
  std::filesystem::remove_all(out);
  std::printf("%s: %zu numeric options, %d runs\n", sweep.program,
              options.size(), runs);
}

INSTANTIATE_TEST_SUITE_P(Executables, OptionSweep, ::testing::ValuesIn(kSweeps),
                         [](const ::testing::TestParamInfo<Sweep>& info) {
                           return std::string(info.param.program);
                         });

}  // namespace
}  // namespace ident
