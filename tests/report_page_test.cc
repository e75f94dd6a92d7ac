// identify's report.html as a user opens it, in headless Chromium: every
// number it plots traced back to its source (the report JSON, and past it
// the logs themselves): the clock, the stretches not fitted (a gap cut
// into the log where it was cut), per joint the torques, the residual's
// histogram (whose spread is the residual RMS) against the noise model and
// its autocorrelation (a slow disturbance put on one joint shows there
// and on no other), the validation log's torques as logged, and the base
// parameters' table in the order asked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ident/logs/log_reader.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/model/model_file.h"
#include "tests/browser_page.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::DrawnPlot;

std::vector<double> Column(const nlohmann::json& rows, size_t i) {
  std::vector<double> out;
  for (const auto& row : rows) out.push_back(row[i].get<double>());
  return out;
}

class ReportPage : public ::testing::Test {
 protected:
  // A PUMA 560 log with a jittered clock (so it is resampled), 30 rows cut
  // out (a gap), identified with a position filter (margins at each
  // segment's ends) and validated on a second log with a regular clock.
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::UniqueTempPath("report_page"));
    std::filesystem::create_directories(*dir_);
    const std::string model = testing::DatasetPath("puma560/model.yaml");
    const std::string trajectory = testing::DatasetPath("puma560/trajectory.csv");
    const testing::ProgramRun train = testing::RunProgram(
        "simulate", model + " " + trajectory + " -o " + *dir_ +
                        "/train.csv --tau-noise 0.05 --time-jitter 2e-5 --seed 1");
    ASSERT_EQ(train.exit_code, 0) << train.err;
    const testing::ProgramRun valid = testing::RunProgram(
        "simulate", model + " " + trajectory + " -o " + *dir_ +
                        "/valid.csv --tau-noise 0.05 --seed 2");
    ASSERT_EQ(valid.exit_code, 0) << valid.err;
    const RobotModel robot = LoadRobotModel(model);
    const JointLog log = ReadJointLog(*dir_ + "/train.csv", robot);
    std::vector<Eigen::Index> kept;
    for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
      if (k < kCutFrom || k >= kCutTo) kept.push_back(k);
    }
    gap_from_ = log.t(kCutFrom - 1);
    gap_to_ = log.t(kCutTo);
    JointLog cut = log;
    cut.t = log.t(kept);
    cut.q = log.q(kept, Eigen::all);
    cut.qd = log.qd(kept, Eigen::all);
    cut.qdd = log.qdd(kept, Eigen::all);
    cut.tau = log.tau(kept, Eigen::all);
    WriteLogCsv(*dir_ + "/cut.csv", cut);
    const testing::ProgramRun identify = testing::RunProgram(
        "identify", *dir_ + "/cut.csv --model " + model +
                        " --cutoff 20 --validate " + *dir_ +
                        "/valid.csv -o " + *dir_ + "/out");
    ASSERT_EQ(identify.exit_code, 0) << identify.err;
  }
  static void TearDownTestSuite() { delete dir_; }

  static constexpr Eigen::Index kCutFrom = 400, kCutTo = 430;
  static std::string* dir_;
  static double gap_from_, gap_to_;
};
std::string* ReportPage::dir_ = nullptr;
double ReportPage::gap_from_ = 0.0, ReportPage::gap_to_ = 0.0;

TEST_F(ReportPage, EveryPlottedNumberReadsBackToItsSource) {
  const std::string html = *dir_ + "/out/report.html";
  const nlohmann::json report =
      nlohmann::json::parse(testing::FileContents(*dir_ + "/out/report.json"));
  const std::string dom = testing::RenderedDom(html);
  ASSERT_THAT(dom, ::testing::HasSubstr("data-rendered=\"yes\""));
  const std::map<std::string, DrawnPlot> plots = testing::Plots(dom);
  for (const auto& [name, plot] : plots) {
    SCOPED_TRACE(name);
    testing::ExpectTicksReadBack(plot);
  }

  // The clock: the largest step per stretch, the median and gap threshold.
  const nlohmann::json& p = report["logs"][0]["preparation"];
  ASSERT_TRUE(p["resampled"].get<bool>());
  ASSERT_EQ(plots.count("clock1"), 1u);
  const DrawnPlot& clock = plots.at("clock1");
  testing::ExpectLineReadsBack(
      clock, clock.points, p["clock_profile"]["t"].get<std::vector<double>>(),
      p["clock_profile"]["largest_step"].get<std::vector<double>>());
  const double median = p["median_step"].get<double>();
  ASSERT_EQ(clock.limit_lines(), 2);
  EXPECT_NEAR(clock.Data({0, clock.limit_y[0]}).y(), median, 1e-5 * clock.y1);
  EXPECT_NEAR(clock.Data({0, clock.limit_y[1]}).y(),
              report["preparation"]["max_gap_steps"].get<double>() * median,
              1e-5 * clock.y1);
  // The largest step is the gap that was cut.
  EXPECT_DOUBLE_EQ(p["largest_step"].get<double>(), gap_to_ - gap_from_);

  // Not fitted: the gap where it was cut, and a margin at each end of each
  // of the two segments as long as the filter's transients.
  ASSERT_EQ(plots.count("dropped1"), 1u);
  const DrawnPlot& dropped = plots.at("dropped1");
  const nlohmann::json& spans = p["dropped"];
  ASSERT_EQ(dropped.bands.size(), spans.size());
  int gaps = 0, margins = 0;
  for (size_t k = 0; k < spans.size(); ++k) {
    const DrawnPlot::Band& band = dropped.bands[k];
    EXPECT_EQ(band.from, spans[k]["from"].get<double>());
    EXPECT_EQ(band.to, spans[k]["to"].get<double>());
    EXPECT_NEAR(dropped.Data({band.x, 0}).x(), band.from,
                1e-5 * (dropped.x1 - dropped.x0));
    EXPECT_THAT(band.label, ::testing::StartsWith(spans[k]["reason"].get<std::string>()));
    const std::string reason = spans[k]["reason"].get<std::string>();
    if (reason == "gap") {
      ++gaps;
      EXPECT_NEAR(band.from, gap_from_, 2 * median);
      EXPECT_NEAR(band.to, gap_to_, 2 * median);
    }
    if (reason == "margin") {
      ++margins;
      EXPECT_EQ(spans[k]["samples"].get<long>(), p["margin"].get<long>());
    }
  }
  EXPECT_EQ(gaps, 1);
  EXPECT_EQ(margins, 4);
  EXPECT_GT(p["margin"].get<long>(), 0);

  const std::vector<double> t = report["plot"]["t"].get<std::vector<double>>();
  const nlohmann::json& shape = report["residual_correlation"];
  const JointLog valid =
      ReadJointLog(*dir_ + "/valid.csv",
                   LoadRobotModel(testing::DatasetPath("puma560/model.yaml")));
  const size_t n = report["joints"].size();
  ASSERT_EQ(n, 6u);
  for (size_t i = 0; i < n; ++i) {
    const std::string j = std::to_string(i + 1);
    SCOPED_TRACE("joint " + j);
    // Torques: measured and predicted as the report holds them.
    const DrawnPlot& tau = plots.at("tau" + j);
    testing::ExpectLineReadsBack(tau, tau.points, t,
                                 Column(report["plot"]["measured"], i));
    testing::ExpectLineReadsBack(tau, tau.lines.at("predicted"), t,
                                 Column(report["plot"]["predicted"], i));
    // The histogram: its bins over +-5 sigma, their counts, every fitted
    // sample counted once, and a spread that is the residual RMS.
    const DrawnPlot& h = plots.at("histogram" + j);
    const std::vector<int> counts = shape["histogram"]["counts"][i].get<std::vector<int>>();
    const double sigma = report["joint_sigma"][i].get<double>();
    const double width = 2 * 5 * sigma / counts.size();
    ASSERT_EQ(h.bars.size(), counts.size());
    long total = shape["histogram"]["below"][i].get<long>() +
                 shape["histogram"]["above"][i].get<long>();
    double second_moment = 0;
    for (size_t b = 0; b < counts.size(); ++b) {
      const Eigen::Vector4d& bar = h.bars[b];  // x, y, width, height (px)
      EXPECT_NEAR(h.Data({bar(0), 0}).x(), -5 * sigma + b * width, 1e-5 * (h.x1 - h.x0));
      EXPECT_NEAR(h.Data({bar(0) + bar(2), 0}).x(), -5 * sigma + (b + 1) * width,
                  1e-5 * (h.x1 - h.x0));
      EXPECT_NEAR(h.Data({0, bar(1)}).y(), counts[b], 1e-5 * (h.y1 - h.y0));
      total += counts[b];
      second_moment += counts[b] * std::pow(-5 * sigma + (b + 0.5) * width, 2);
    }
    EXPECT_EQ(total, report["samples"].get<long>());
    // To 1 %: bins of sigma / 4 add (sigma / 4)^2 / 12 to the variance
    // (0.26 % of the spread), and sigma's N - r/n against the RMS's N the
    // rest (0.06 % to 0.58 % on the shipped logs).
    EXPECT_NEAR(std::sqrt(second_moment / total),
                report["residual_rms"][i].get<double>(),
                0.01 * report["residual_rms"][i].get<double>());
    // The noise model's Gaussian peaks at total * width / (sigma sqrt(2 pi)).
    double peak = 0;
    for (const Eigen::Vector2d& v : h.lines.at("noise model")) {
      peak = std::max(peak, h.Data(v).y());
    }
    EXPECT_NEAR(peak, total * width / (sigma * std::sqrt(2 * M_PI)), 1e-3 * peak);
    // The autocorrelation over lags in seconds, 1 at lag 0, its lag 1 the
    // report's; white noise on every joint here.
    const DrawnPlot& acf = plots.at("autocorrelation" + j);
    const std::vector<double> values = shape["autocorrelation"][i].get<std::vector<double>>();
    std::vector<double> lags;
    for (size_t k = 0; k < values.size(); ++k) {
      lags.push_back(k * shape["lag_step"].get<double>());
    }
    testing::ExpectLineReadsBack(acf, acf.points, lags, values);
    EXPECT_DOUBLE_EQ(values[0], 1.0);
    EXPECT_DOUBLE_EQ(values[1], shape["lag1"][i].get<double>());
    const double band = 1.96 / std::sqrt(report["samples"].get<double>());
    ASSERT_EQ(acf.limit_lines(), 2);
    EXPECT_NEAR(acf.Data({0, acf.limit_y[1]}).y(), band, 1e-5 * (acf.y1 - acf.y0));
    // The validation log's torques, as logged (its clock is regular).
    const DrawnPlot& v = plots.at("validation" + j);
    const std::vector<double> vt = report["validation"]["plot"]["t"].get<std::vector<double>>();
    std::vector<double> logged;
    for (const double at : vt) {
      const Eigen::Index k = std::lower_bound(valid.t.data(),
                                              valid.t.data() + valid.num_samples(), at) -
                             valid.t.data();
      ASSERT_LT(k, valid.num_samples());
      ASSERT_DOUBLE_EQ(valid.t(k), at);
      logged.push_back(valid.tau(k, i));
    }
    testing::ExpectLineReadsBack(v, v.points, vt, logged);
    testing::ExpectLineReadsBack(
        v, v.lines.at("predicted"), vt,
        Column(report["validation"]["plot"]["predicted"], i));
  }
}

// A parameter table's rows hold the report's numbers: value, sigma, %sigma
// (100 sigma / |value|) and a bar 4 px per %, full at 50 %; `value_of(k)`
// and `std_of(k)` give row k's from the JSON (1-based).
template <typename Value, typename Std>
void ExpectTableHoldsTheReport(const std::vector<testing::TableRow>& rows,
                               size_t expected_rows, Value value_of, Std std_of) {
  ASSERT_EQ(rows.size(), expected_rows);
  for (const testing::TableRow& row : rows) {
    SCOPED_TRACE("row " + std::to_string(row.index));
    ASSERT_GE(row.cells.size(), 5u);
    const size_t c = row.cells.size();  // ..., value, sigma, %sigma, bar
    const double value = value_of(row.index), sigma = std_of(row.index);
    EXPECT_NEAR(std::stod(row.cells[c - 4]), value, 1e-5 * std::abs(value));
    EXPECT_NEAR(std::stod(row.cells[c - 3]), sigma, 1e-2 * sigma);
    const double percent = 100 * sigma / std::abs(value);
    EXPECT_NEAR(std::stod(row.cells[c - 2]), percent, 1e-2 * percent);
    EXPECT_NEAR(std::stod(row.cells[c - 1]), std::min(200.0, 4 * percent), 0.06);
  }
}

// The base parameters' table: every parameter a row with the report's
// numbers, in the order asked for by the page's hash (descending %sigma).
TEST_F(ReportPage, TheParameterTableHoldsTheNumbersAndSortsAsAsked) {
  const nlohmann::json report =
      nlohmann::json::parse(testing::FileContents(*dir_ + "/out/report.json"));
  const nlohmann::json& b = report["base_parameters"];
  const std::vector<testing::TableRow> rows = testing::TableRows(
      testing::RenderedDom(*dir_ + "/out/report.html", "sort=std_percent&down"),
      "parameters");
  ExpectTableHoldsTheReport(
      rows, b.size(), [&](int k) { return b[k - 1]["value"].get<double>(); },
      [&](int k) { return b[k - 1]["std"].get<double>(); });
  std::vector<int> order;
  for (const testing::TableRow& row : rows) order.push_back(row.index);
  for (size_t k = 1; k < order.size(); ++k) {
    EXPECT_GE(b[order[k - 1] - 1]["std_percent"].get<double>(),
              b[order[k] - 1]["std_percent"].get<double>());
  }
  std::sort(order.begin(), order.end());
  for (size_t k = 0; k < order.size(); ++k) EXPECT_EQ(order[k], int(k) + 1);
}

// The payload's page: mass, centre of mass and inertia, each a row with
// the report's numbers; the mass within 3 sigma of the one simulated.
TEST_F(ReportPage, ThePayloadTableHoldsTheNumbers) {
  const std::string model = testing::DatasetPath("panda/model.yaml");
  std::ofstream(*dir_ + "/payload.yaml")
      << "payload:\n  mass: 2.5\n  com: [0.02, -0.03, 0.08]\n"
         "  inertia: [0.006, 0.0002, 0.007, -0.0003, 0.0001, 0.004]\n";
  const testing::ProgramRun simulate = testing::RunProgram(
      "simulate", model + " " + testing::DatasetPath("panda/trajectory.csv") +
                      " --tau-noise 0.2 --seed 3 --payload " + *dir_ +
                      "/payload.yaml -o " + *dir_ + "/loaded.csv");
  ASSERT_EQ(simulate.exit_code, 0) << simulate.err;
  const testing::ProgramRun identify = testing::RunProgram(
      "identify", *dir_ + "/loaded.csv --model " + model + " --payload -o " +
                      *dir_ + "/payload");
  ASSERT_EQ(identify.exit_code, 0) << identify.err;
  const nlohmann::json p = nlohmann::json::parse(
      testing::FileContents(*dir_ + "/payload/report.json"))["payload"];
  // Rows: mass, com x, y, z, then the six inertia entries.
  auto pick = [&](const char* value, const char* com, const char* inertia) {
    return [=](int k) {
      return k == 1   ? p[value].get<double>()
             : k <= 4 ? p[com][k - 2].get<double>()
                      : p[inertia][k - 5].get<double>();
    };
  };
  const std::vector<testing::TableRow> rows = testing::TableRows(
      testing::RenderedDom(*dir_ + "/payload/report.html"), "payload-parameters");
  ExpectTableHoldsTheReport(rows, 10, pick("mass", "com", "inertia"),
                            pick("mass_std", "com_std", "inertia_std"));
  EXPECT_NEAR(p["mass"].get<double>(), 2.5, 3 * p["mass_std"].get<double>());
}

// The drive-gain page: a gain per joint and every base parameter (in
// N m), each a row with the report's numbers; the gains within 4 sigma of
// the torque constants simulated.
TEST_F(ReportPage, TheDriveGainTablesHoldTheNumbers) {
  const std::string model = testing::DatasetPath("panda/model.yaml");
  const std::string trajectory = testing::DatasetPath("panda/trajectory.csv");
  std::ofstream(*dir_ + "/load.yaml")
      << "payload: {mass: 2.5, com: [0.02, -0.03, 0.08], inertia: [0.006, "
         "0.0002, 0.007, -0.0003, 0.0001, 0.004]}\n";
  const std::string k = " --torque-constants 0.9,0.8,1.1,1.2,0.5,0.6,0.7";
  for (const std::string& run :
       {" --payload " + *dir_ + "/load.yaml -o " + *dir_ + "/i_loaded.csv",
        " --seed 2 -o " + *dir_ + "/i_unloaded.csv"}) {
    const testing::ProgramRun r = testing::RunProgram(
        "simulate", model + " " + trajectory + " --tau-noise 0.2" + k + run);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const testing::ProgramRun identify = testing::RunProgram(
      "identify", *dir_ + "/i_loaded.csv --model " + model + " --unloaded " +
                      *dir_ + "/i_unloaded.csv --known-payload-mass 2.5 "
                      "--current-columns i{i} --torque-constants "
                      "1,1,1,1,0.6,0.6,0.6 -o " + *dir_ + "/gains");
  ASSERT_EQ(identify.exit_code, 0) << identify.err;
  const nlohmann::json report =
      nlohmann::json::parse(testing::FileContents(*dir_ + "/gains/report.json"));
  const std::string dom = testing::RenderedDom(*dir_ + "/gains/report.html");
  ASSERT_THAT(dom, ::testing::HasSubstr("data-rendered=\"yes\""));
  const nlohmann::json& gains = report["drive_gains"];
  ExpectTableHoldsTheReport(
      testing::TableRows(dom, "gains"), 7,
      [&](int j) { return gains[j - 1]["value"].get<double>(); },
      [&](int j) { return gains[j - 1]["std"].get<double>(); });
  const double truth[] = {0.9, 0.8, 1.1, 1.2, 0.5, 0.6, 0.7};
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(gains[j]["value"].get<double>(), truth[j],
                4 * gains[j]["std"].get<double>())
        << "joint " << j + 1;
  }
  const nlohmann::json& b = report["base_parameters"];
  ExpectTableHoldsTheReport(
      testing::TableRows(dom, "parameters"), b.size(),
      [&](int j) { return b[j - 1]["value"].get<double>(); },
      [&](int j) { return b[j - 1]["std"].get<double>(); });
}

// A disturbance on joint 2's torque (0.5 N m at 3 Hz, ten times the
// noise, faster than the trajectory's harmonics so that no parameter
// absorbs it) stays in its residual: its autocorrelation at one lag is
// near 1, the other joints' near 0.
TEST_F(ReportPage, ACorrelatedResidualShowsInItsJointsAutocorrelation) {
  const RobotModel robot = LoadRobotModel(testing::DatasetPath("puma560/model.yaml"));
  JointLog log = ReadJointLog(*dir_ + "/valid.csv", robot);
  for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
    log.tau(k, 1) += 0.5 * std::sin(2 * M_PI * 3.0 * log.t(k));
  }
  WriteLogCsv(*dir_ + "/disturbed.csv", log);
  const testing::ProgramRun identify = testing::RunProgram(
      "identify", *dir_ + "/disturbed.csv --model " +
                      testing::DatasetPath("puma560/model.yaml") + " -o " +
                      *dir_ + "/disturbed");
  ASSERT_EQ(identify.exit_code, 0) << identify.err;
  const nlohmann::json report = nlohmann::json::parse(
      testing::FileContents(*dir_ + "/disturbed/report.json"));
  const nlohmann::json& acf = report["residual_correlation"]["autocorrelation"];
  for (size_t i = 0; i < 6; ++i) {
    const double lag1 = acf[i][1].get<double>();
    std::printf("joint %zu: autocorrelation at lag 1 %.3f\n", i + 1, lag1);
    if (i == 1) {
      EXPECT_GT(lag1, 0.8) << "joint " << i + 1;
    } else {
      EXPECT_LT(std::abs(lag1), 0.3) << "joint " << i + 1;
    }
  }
  const std::map<std::string, DrawnPlot> plots =
      testing::Plots(testing::RenderedDom(*dir_ + "/disturbed/report.html"));
  const DrawnPlot& drawn = plots.at("autocorrelation2");
  EXPECT_GT(drawn.Data(drawn.points[1]).y(), 0.8);
}

// A log fitted as logged (streamed: no filter, no resampling) still shows
// its clock: the CSV's median and largest step, and its profile drawn.
TEST_F(ReportPage, AStreamedLogShowsItsClockAsRecorded) {
  const std::string log = testing::DatasetPath("puma560/log.csv");
  const testing::ProgramRun identify =
      testing::RunProgram("identify", log + " -o " + *dir_ + "/streamed");
  ASSERT_EQ(identify.exit_code, 0) << identify.err;
  const nlohmann::json p = nlohmann::json::parse(testing::FileContents(
      *dir_ + "/streamed/report.json"))["logs"][0]["preparation"];
  ASSERT_TRUE(p["streamed"].get<bool>());
  const JointLog rows =
      ReadJointLog(log, LoadRobotModel(testing::DatasetPath("puma560/model.yaml")));
  std::vector<double> steps;
  for (Eigen::Index k = 1; k < rows.num_samples(); ++k) {
    steps.push_back(rows.t(k) - rows.t(k - 1));
  }
  EXPECT_EQ(p["largest_step"].get<double>(),
            *std::max_element(steps.begin(), steps.end()));
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  EXPECT_EQ(p["median_step"].get<double>(), steps[steps.size() / 2]);
  EXPECT_EQ(p["t_first"].get<double>(), rows.t(0));
  const std::map<std::string, DrawnPlot> plots =
      testing::Plots(testing::RenderedDom(*dir_ + "/streamed/report.html"));
  ASSERT_EQ(plots.count("clock1"), 1u);
  const DrawnPlot& clock = plots.at("clock1");
  testing::ExpectLineReadsBack(
      clock, clock.points, p["clock_profile"]["t"].get<std::vector<double>>(),
      p["clock_profile"]["largest_step"].get<std::vector<double>>());
  EXPECT_TRUE(plots.at("dropped1").bands.empty());
}

// The page as it opens, in docs/ (IDENT_UPDATE_DOCS_IMAGES=1 rewrites it):
// not blank.
TEST_F(ReportPage, AScreenshotShowsThePage) {
  const char* update = std::getenv("IDENT_UPDATE_DOCS_IMAGES");
  const std::string png = update != nullptr && std::string(update) == "1"
                              ? std::string(IDENT_DOCS_DIR) + "/images/report.png"
                              : "";
  const testing::Screenshot shot =
      testing::TakeScreenshot(*dir_ + "/out/report.html", "", 1500, 1700, png);
  ASSERT_TRUE(shot.ok());
  long ink = 0;
  for (size_t p = 0; p + 3 < shot.rgba.size(); p += 4) {
    ink += shot.rgba[p] < 200 || shot.rgba[p + 1] < 200 || shot.rgba[p + 2] < 200;
  }
  EXPECT_GT(static_cast<double>(ink) / (shot.width * shot.height), 0.03);
}

}  // namespace
}  // namespace ident
