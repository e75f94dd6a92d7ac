// excite --export ros2 / urscript: the files a controller plays, parsed
// back (the ROS 2 goal by yaml-cpp, the URScript by a parser of its
// arrays) to the CSV's samples, on the controller's period, with rates
// that are the positions' differences.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "tests/test_support.h"

namespace ident {
namespace {

// The trajectory CSV's rows (t, q.., qd.., qdd..) as numbers.
std::vector<std::vector<double>> CsvRows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Central differences of `x` (samples k - 1, k + 1) against `dx`, over
// the largest |dx|: small where the rates are the values' derivatives.
double WorstDifferenceMismatch(const std::vector<std::vector<double>>& x,
                               const std::vector<std::vector<double>>& dx,
                               double h) {
  double worst = 0.0, largest = 0.0;
  for (size_t k = 1; k + 1 < x.size(); ++k) {
    for (size_t j = 0; j < x[k].size(); ++j) {
      worst = std::max(worst, std::abs((x[k + 1][j] - x[k - 1][j]) / (2 * h) -
                                       dx[k][j]));
      largest = std::max(largest, std::abs(dx[k][j]));
    }
  }
  return worst / largest;
}

struct Exported {
  std::string csv, ros2, script;
};

// A random PUMA trajectory at 250 Hz with a home move, and its exports.
Exported Excite() {
  const std::string csv = testing::UniqueTempPath("export_traj.csv");
  const testing::ProgramRun run = testing::RunProgram(
      "excite", testing::DatasetPath("puma560/model.yaml") +
                    " --random --period 5 --rate 250 --home 0,0.5,-0.5,0,0,0"
                    " --export ros2 --export urscript --lookahead-time 0.05"
                    " --servo-gain 500 -o " + csv);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::string stem = csv.substr(0, csv.size() - 4);
  return {csv, stem + ".ros2.yaml", stem + ".script"};
}

TEST(ControllerExport, TheRos2GoalIsTheCsvOnTheControllersPeriod) {
  const Exported files = Excite();
  const std::vector<std::vector<double>> rows = CsvRows(files.csv);
  const YAML::Node goal = YAML::LoadFile(files.ros2);
  const YAML::Node trajectory = goal["trajectory"];
  const std::vector<std::string> names =
      trajectory["joint_names"].as<std::vector<std::string>>();
  EXPECT_EQ(names, (std::vector<std::string>{"j1", "j2", "j3", "j4", "j5",
                                             "j6"}));
  const YAML::Node points = trajectory["points"];
  ASSERT_EQ(points.size(), rows.size());
  const int n = 6;
  std::vector<std::vector<double>> q, qd, qdd;
  for (size_t k = 0; k < rows.size(); ++k) {
    const YAML::Node p = points[k];
    q.push_back(p["positions"].as<std::vector<double>>());
    qd.push_back(p["velocities"].as<std::vector<double>>());
    qdd.push_back(p["accelerations"].as<std::vector<double>>());
    for (int j = 0; j < n; ++j) {
      // The CSV's 17 digits and the goal's shortest ones: the same doubles.
      ASSERT_EQ(q[k][j], rows[k][1 + j]) << "sample " << k;
      ASSERT_EQ(qd[k][j], rows[k][1 + n + j]) << "sample " << k;
      ASSERT_EQ(qdd[k][j], rows[k][1 + 2 * n + j]) << "sample " << k;
    }
    // k / 250 Hz = 4 ms steps, to the nanosecond.
    const std::int64_t ns =
        p["time_from_start"]["sec"].as<std::int64_t>() * 1000000000 +
        p["time_from_start"]["nanosec"].as<std::int64_t>();
    ASSERT_EQ(ns, static_cast<std::int64_t>(k) * 4000000) << "sample " << k;
    ASSERT_LT(p["time_from_start"]["nanosec"].as<std::int64_t>(), 1000000000);
  }
  // At rest at both ends (the home move), rates from the differences.
  for (int j = 0; j < n; ++j) {
    EXPECT_EQ(qd.front()[j], 0.0);
    EXPECT_EQ(qd.back()[j], 0.0);
  }
  // The jerk steps where the home moves meet the Fourier series set the
  // second. Rates one sample late fail both.
  const double velocity = WorstDifferenceMismatch(q, qd, 0.004);
  const double acceleration = WorstDifferenceMismatch(qd, qdd, 0.004);
  std::vector<std::vector<double>> late_qd = qd, late_qdd = qdd;
  late_qd.insert(late_qd.begin(), qd.front());
  late_qdd.insert(late_qdd.begin(), qdd.front());
  const double late_velocity = WorstDifferenceMismatch(q, late_qd, 0.004);
  const double late_acceleration = WorstDifferenceMismatch(qd, late_qdd, 0.004);
  std::printf("differences against the rates: qd %.2e, qdd %.2e (one sample "
              "late: %.2e, %.2e)\n", velocity, acceleration, late_velocity,
              late_acceleration);
  EXPECT_LT(velocity, 1e-3);
  EXPECT_LT(acceleration, 5e-3);
  EXPECT_GT(late_velocity, 1e-3);
  EXPECT_GT(late_acceleration, 5e-3);
}

TEST(ControllerExport, TheUrScriptServoesThroughTheCsvAt250Hz) {
  const Exported files = Excite();
  const std::vector<std::vector<double>> rows = CsvRows(files.csv);
  const std::string script = testing::FileContents(files.script);
  // The array of samples: "q = [[...],\n [...]]".
  const size_t begin = script.find("q = [[");
  const size_t end = script.find("]]", begin);
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const std::string array = script.substr(begin + 5, end - begin - 4);
  std::vector<std::vector<double>> q;
  const std::regex row(R"(\[([^\[\]]*)\])");
  for (auto it = std::sregex_iterator(array.begin(), array.end(), row);
       it != std::sregex_iterator(); ++it) {
    std::vector<double> values;
    std::stringstream cells((*it)[1].str());
    std::string cell;
    while (std::getline(cells, cell, ',')) values.push_back(std::stod(cell));
    q.push_back(values);
  }
  ASSERT_EQ(q.size(), rows.size());
  std::vector<std::vector<double>> qd;
  for (size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(q[k].size(), 6u);
    for (int j = 0; j < 6; ++j) ASSERT_EQ(q[k][j], rows[k][1 + j]);
    qd.emplace_back(rows[k].begin() + 7, rows[k].begin() + 13);
  }
  EXPECT_LT(WorstDifferenceMismatch(q, qd, 0.004), 1e-3);
  // The program: movej to the start, servoj through every sample at the
  // period with the options, stop at the end.
  const size_t movej = script.find("movej(q[0], a=0.5, v=0.25)");
  const size_t loop = script.find("while i < " + std::to_string(rows.size()) + ":");
  const size_t servoj =
      script.find("servoj(q[i], t=0.004, lookahead_time=0.05, gain=500)");
  const size_t stopj = script.find("stopj(");
  ASSERT_NE(movej, std::string::npos) << script.substr(end, 400);
  ASSERT_NE(loop, std::string::npos);
  ASSERT_NE(servoj, std::string::npos);
  ASSERT_NE(stopj, std::string::npos);
  EXPECT_TRUE(end < movej && movej < loop && loop < servoj && servoj < stopj);
}

// Without --rate a URScript export samples at the UR controller's 500 Hz.
TEST(ControllerExport, UrScriptDefaultsToTheControllersRate) {
  const std::string csv = testing::UniqueTempPath("export_500.csv");
  const testing::ProgramRun run = testing::RunProgram(
      "excite", testing::DatasetPath("puma560/model.yaml") +
                    " --random --period 2 --export urscript -o " + csv);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(CsvRows(csv).size(), 1001u);  // 2 s at 500 Hz, both ends
  const std::string script =
      testing::FileContents(csv.substr(0, csv.size() - 4) + ".script");
  EXPECT_NE(script.find("servoj(q[i], t=0.002,"), std::string::npos);
}

}  // namespace
}  // namespace ident
