// The identify commands README.md and docs/real-logs.md give, run for real
// on simulated logs with the noise and the controller clock of the README's
// example (simulate --tau-noise 0.05 --q-noise 1e-4 --time-jitter 0.00015
// --time-gaps 0.01,1,8): over 20 seeds, the errors against the truth over
// the sigma each reports have a mean z^2 within [0.7, 1.4].
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace ident {
namespace {

// Mean z^2 of one report against the truth its log's sidecar holds.
double MeanZSquared(const nlohmann::json& report, const nlohmann::json& truth) {
  const std::vector<double> z = testing::ReportZ(report, truth);
  double sum = 0.0;
  for (const double v : z) sum += v * v;
  return z.empty() ? 0.0 : sum / static_cast<double>(z.size());
}

struct DocumentedCommand {
  const char* where;
  const char* options;
};

TEST(DocumentedCommands, ErrorsOverTheirSigmaHaveMeanZSquaredNearOne) {
  const DocumentedCommand commands[] = {
      {"README identify log.csv", ""},
      {"README, the jittered log", "--method ols --cutoff 2 --derive "
                                   "--torque-cutoff 2"},
      {"README, several experiments", "--cutoff 2 --derive"},
      {"real-logs.md, franka", "--cutoff 2 --derive --torque-cutoff 2"},
      {"real-logs.md, ur-rtde and ros-joint-states", "--derive --cutoff 5"},
      {"README, robust", "--method huber"},
  };
  const std::string model = testing::DatasetPath("panda/model.yaml");
  constexpr int kSeeds = 20;
  std::vector<std::vector<double>> per_seed(std::size(commands));
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const std::string log =
        testing::UniqueTempPath("documented_" + std::to_string(seed)) + ".csv";
    const testing::ProgramRun sim = testing::RunProgram(
        "simulate",
        model + " " + testing::DatasetPath("panda/trajectory.csv") +
            " --tau-noise 0.05 --q-noise 1e-4 --time-jitter 0.00015"
            " --time-gaps 0.01,1,8 --seed " + std::to_string(seed) + " -o " +
            log);
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
    const nlohmann::json truth =
        testing::ReadJson(log.substr(0, log.size() - 4) + ".json")["true_parameters"];
    for (std::size_t c = 0; c < std::size(commands); ++c) {
      const std::string out = testing::UniqueTempPath(
          "documented_" + std::to_string(seed) + "_" + std::to_string(c));
      const testing::ProgramRun r = testing::RunProgram(
          "identify", log + " --model " + model + " " + commands[c].options +
                          " -o " + out);
      ASSERT_EQ(r.exit_code, 0) << commands[c].options << ": " << r.err;
      per_seed[c].push_back(
          MeanZSquared(testing::ReadJson(out + "/report.json"), truth));
    }
  }
  for (std::size_t c = 0; c < std::size(commands); ++c) {
    double mean = 0.0;
    for (const double v : per_seed[c]) mean += v / kSeeds;
    std::printf("%s (%s): mean z^2 %.3f\n", commands[c].where,
                commands[c].options, mean);
    EXPECT_GT(mean, 0.7) << commands[c].where << ": " << commands[c].options;
    EXPECT_LT(mean, 1.4) << commands[c].where << ": " << commands[c].options;
  }
}

}  // namespace
}  // namespace ident
