// The real Staubli TX40 recording (../shared/data/tx40/), identified through
// the real executable with the processing its README gives, against the
// earlier published result (TX40_bp_5.csv).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "tests/test_support.h"

namespace ident {
namespace {

using Combination = std::map<std::string, double>;

// "Izz1 + 1.0*Ia1 - 0.225*m3" -> {Izz1: 1, Ia1: 1, m3: -0.225}, with the
// published names fs (Coulomb) and off (offset) as ours, fc and fo.
Combination Parse(const std::string& expression) {
  Combination c;
  static const std::regex term(
      R"(([+-]?)\s*(?:([0-9.eE+-]+)\*)?([A-Za-z]+\d+))");
  std::string rest = expression;
  for (std::sregex_iterator it(rest.begin(), rest.end(), term), end; it != end;
       ++it) {
    const std::smatch& m = *it;
    double value = m[2].matched ? std::stod(m[2].str()) : 1.0;
    if (m[1].str() == "-") value = -value;
    std::string name = m[3].str();
    if (name.rfind("fs", 0) == 0) name = "fc" + name.substr(2);
    if (name.rfind("off", 0) == 0) name = "fo" + name.substr(3);
    c[name] = value;
  }
  return c;
}

bool Same(const Combination& a, const Combination& b) {
  if (a.size() != b.size()) return false;
  for (const auto& [name, value] : a) {
    const auto it = b.find(name);
    if (it == b.end() || std::abs(it->second - value) > 1e-3) return false;
  }
  return true;
}

TEST(Tx40Recording, MostBaseValuesAgreeWithThePublishedIdentification) {
  if (!std::filesystem::exists(std::string(IDENT_SHARED_DATA_DIR) + "/tx40")) {
    GTEST_SKIP() << "the TX40 recording (../shared/data/tx40) is not beside "
                    "this checkout";
  }
  const std::string dir = std::string(IDENT_SHARED_DATA_DIR) + "/tx40/";
  const std::string out = testing::UniqueTempPath("tx40");
  const testing::ProgramRun r = testing::RunProgram(
      "identify",
      dir + "pos_read_data.csv --model " +
          testing::DatasetPath("tx40/model.yaml") +
          " --sample-period 0.0002 --position-columns 'Joint_{i}' "
          "--torque-columns 'Joint_{i}' --torque-file " +
          dir +
          "curr_data.csv --motor-side --cutoff 100 --derive --margin 20 "
          "--decimate 100 --min-speed 0.02 -o " +
          out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream report_file(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  std::ifstream published(dir + "TX40_bp_5.csv");
  std::string line;
  int matched = 0, within = 0;
  std::set<std::string> disagreeing;  // our names of the base parameters
  while (std::getline(published, line)) {
    // expression, OLS value, OLS %sigma, WLS value, WLS %sigma
    const size_t c4 = line.rfind(','), c3 = line.rfind(',', c4 - 1),
                 c2 = line.rfind(',', c3 - 1), c1 = line.rfind(',', c2 - 1);
    const Combination theirs = Parse(line.substr(0, c1));
    const double wls = std::stod(line.substr(c3 + 1, c4 - c3 - 1));
    for (const auto& b : report["base_parameters"]) {
      Combination ours;
      for (const auto& [name, value] : b["combination"].items()) {
        ours[name] = value.get<double>();
      }
      if (!Same(ours, theirs)) continue;
      ++matched;
      const bool agrees = std::abs(b["value"].get<double>() - wls) <=
                          3 * b["std"].get<double>();
      within += agrees;
      if (!agrees) disagreeing.insert(b["name"].get<std::string>());
    }
  }
  // 57 of their 60 combinations are ours too (their three motor-6 coupling
  // terms are our motor-6 drive parameters); 55 agree within 3 sigma, the
  // other two being fv5 and fc6, which their coupling terms share: named.
  EXPECT_EQ(matched, 57);
  EXPECT_EQ(within, 55);
  EXPECT_EQ(disagreeing, (std::set<std::string>{"fc6R", "fv5R"}));
  RecordProperty("within_3_sigma", within);
  // Per joint, the residual RMS as measured (2026-12-23: 1.540, 1.501,
  // 1.046, 0.450, 1.030, 0.520 N m) with 5 % room: a fit that explains the
  // recording less well on any joint fails.
  const double kMeasuredRms[] = {1.540, 1.501, 1.046, 0.450, 1.030, 0.520};
  ASSERT_EQ(report["residual_rms"].size(), 6u);
  for (int j = 0; j < 6; ++j) {
    EXPECT_LT(report["residual_rms"][j].get<double>(), 1.05 * kMeasuredRms[j])
        << "joint " << j + 1;
  }
}

}  // namespace
}  // namespace ident
