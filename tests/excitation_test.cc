#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "excitation/fourier_trajectory.h"
#include "excitation/trajectory_quality.h"
#include "ident/dynamics/regressor.h"
#include "ident/logs/log_reader.h"
#include "ident/model/model_file.h"
#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

constexpr double kStep = 1e-5;
// Central differences of a smooth series: h^2 truncation, eps/h round-off.
constexpr double kFiniteDifferenceTolerance = 1e-7;

TEST(FourierTrajectory, RatesAreTheDerivativesOfThePositions) {
  const RobotModel model = testing::LoadDataset("panda");
  const FourierTrajectory tr =
      RandomFeasibleTrajectory(model, 5, 2 * M_PI / 10, 3);
  const int n = model.num_joints();
  Eigen::VectorXd q(n), qd(n), qdd(n), qp(n), qdp(n), qddp(n), qm(n), qdm(n),
      qddm(n);
  for (const double t : {0.3, 2.7, 6.1, 9.9}) {
    tr.Evaluate(t, q, qd, qdd);
    tr.Evaluate(t + kStep, qp, qdp, qddp);
    tr.Evaluate(t - kStep, qm, qdm, qddm);
    EXPECT_TRUE(
        MatricesNear(qd, (qp - qm) / (2 * kStep), kFiniteDifferenceTolerance));
    EXPECT_TRUE(MatricesNear(
        qdd, (qdp - qdm) / (2 * kStep), kFiniteDifferenceTolerance));
  }
}

TEST(FourierTrajectory, StartsAndEndsAtRestAndIsPeriodic) {
  const RobotModel model = testing::LoadDataset("puma560");
  const FourierTrajectory tr =
      RandomFeasibleTrajectory(model, 5, 2 * M_PI / 8, 4);
  const int n = model.num_joints();
  Eigen::VectorXd q0(n), qd0(n), qdd0(n), qT(n), qdT(n), qddT(n);
  tr.Evaluate(0.0, q0, qd0, qdd0);
  tr.Evaluate(tr.period(), qT, qdT, qddT);
  EXPECT_TRUE(MatricesNear(qd0, Eigen::VectorXd::Zero(n), 1e-12));
  EXPECT_TRUE(MatricesNear(qdd0, Eigen::VectorXd::Zero(n), 1e-12));
  EXPECT_TRUE(MatricesNear(qdT, Eigen::VectorXd::Zero(n), 1e-12));
  EXPECT_TRUE(MatricesNear(qT, q0, 1e-12));
}

TEST(FourierTrajectory, RandomTrajectoriesHoldTheLimitsOnADenseGrid) {
  for (const std::string name : {"puma560", "panda", "stanford", "tx40"}) {
    const RobotModel model = testing::LoadDataset(name);
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
      const FourierTrajectory tr =
          RandomFeasibleTrajectory(model, 5, 2 * M_PI / 10, seed);
      // 10x denser than the 100 Hz export.
      ASSERT_TRUE(CheckLimits(model, tr, 10000).Holds()) << name << " " << seed;
    }
  }
}

TEST(FourierTrajectory, SeedsDecide) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const FourierTrajectory a = RandomFeasibleTrajectory(model, 4, 1.0, 7);
  const FourierTrajectory b = RandomFeasibleTrajectory(model, 4, 1.0, 7);
  const FourierTrajectory c = RandomFeasibleTrajectory(model, 4, 1.0, 8);
  EXPECT_EQ(a.a, b.a);
  EXPECT_EQ(a.b, b.b);
  EXPECT_NE(a.a, c.a);
}

TEST(FourierTrajectory, ImpossibleLimitsAreAnError) {
  RobotDescription d = testing::LoadDataset("uarm2").description();
  d.joints[1].limits.qd_max = 0.0;
  const RobotModel model(d);
  EXPECT_THAT([&] { RandomFeasibleTrajectory(model, 5, 1.0, 1); },
              ::testing::ThrowsMessage<InputError>(
                  ::testing::HasSubstr("expected positive qd and qdd limits")));
  EXPECT_THROW(
      RandomFeasibleTrajectory(testing::LoadDataset("uarm2"), 1, 1.0, 1),
      InputError);
}

TEST(TrajectoryQuality, AStillJointMakesTheRegressorSingular) {
  const RobotModel model = testing::LoadDataset("uarm2");
  const BaseParameters base = ComputeBaseParameters(model);
  JointLog moving =
      RandomFeasibleTrajectory(model, 5, 2 * M_PI / 10, 2).Sample(100);
  const TrajectoryQuality good = EvaluateTrajectory(model, base, moving);
  EXPECT_LT(good.condition_number, 1e3);
  EXPECT_GT(good.q_margin, 0.0);
  EXPECT_GT(good.tau_margin, 0.0);
  moving.qd.col(2).setZero();
  moving.qdd.col(2).setZero();
  EXPECT_GT(EvaluateTrajectory(model, base, moving).condition_number, 1e8);
}


// The streamed QR against a second algorithm: the SVD of the whole stacked,
// column-scaled base regressor.
TEST(TrajectoryQuality, EqualsTheSvdOfTheWholeScaledRegressor) {
  const RobotModel model = testing::LoadDataset("puma560");
  const BaseParameters base = ComputeBaseParameters(model);
  // 1 001 states: several blocks, and all of them enter (under 2 000).
  const JointLog trajectory =
      RandomFeasibleTrajectory(model, 5, 2 * M_PI / 10, 3).Sample(100);
  ASSERT_EQ(trajectory.num_samples(), 1001);
  const TrajectoryQuality quality =
      EvaluateTrajectory(model, base, trajectory);
  Eigen::MatrixXd W = BaseRegressor(
      base,
      ObservationMatrix(model, trajectory.q, trajectory.qd, trajectory.qdd));
  for (Eigen::Index c = 0; c < W.cols(); ++c) W.col(c).normalize();
  const Eigen::VectorXd sv =
      Eigen::JacobiSVD<Eigen::MatrixXd>(W).singularValues();
  EXPECT_NEAR(quality.condition_number / (sv(0) / sv(sv.size() - 1)),
              1.0,
              1e-9);
  double log_det = 0.0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) {
    log_det += 2.0 * std::log(sv(i)) - std::log(double(W.rows()));
  }
  EXPECT_NEAR(quality.log_det, log_det, 1e-8 * std::abs(log_det));
  EXPECT_TRUE(quality.undetermined.empty());
}
TEST(ExciteCli, SameSeedSameBytesAndEvaluation) {
  std::vector<std::string> contents;
  for (const char* seed : {"5", "5", "6"}) {
    const std::string path = testing::UniqueTempPath(
        "excite_" + std::to_string(contents.size()) + ".csv");
    const testing::ProgramRun r =
        testing::RunProgram("excite",
                            testing::DatasetPath("panda/model.yaml") + " -o " +
                                path + " --random --seed " + seed);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    contents.push_back(s.str());
  }
  EXPECT_EQ(contents[0], contents[1]);
  EXPECT_NE(contents[0], contents[2]);
  const testing::ProgramRun evaluate = testing::RunProgram(
      "excite",
      testing::DatasetPath("panda/model.yaml") + " --evaluate " +
          testing::UniqueTempPath("excite_0.csv"));
  EXPECT_EQ(evaluate.exit_code, 0) << evaluate.err;
  EXPECT_THAT(evaluate.out, ::testing::HasSubstr("condition_number"));
  EXPECT_EQ(
      testing::RunProgram("excite", testing::DatasetPath("panda/model.yaml"))
          .exit_code,
      2);
}

// A period that is not a whole number of samples (the Panda at omega_f =
// 0.15 pi, 13.33 s) is rounded to one at every rate, so that the CSV's
// first and last rows are at rest to round-off and its last row is at the
// period the JSON gives; stderr and the JSON say so.
TEST(ExciteCli, EndsExactlyAtRestAtAnyRate) {
  const std::string model_path = testing::DatasetPath("panda/model.yaml");
  const RobotModel model = LoadRobotModel(model_path);
  for (const char* rate : {"100", "500", "1000"}) {
    SCOPED_TRACE(rate);
    const std::string path =
        testing::UniqueTempPath(std::string("rest_") + rate + ".csv");
    const testing::ProgramRun r = testing::RunProgram(
        "excite", model_path + " -o " + path +
                      " --random --period 13.333333333333334 --rate " + rate);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr("so that the last row is at rest"));
    const JointLog log = ReadJointLog(path, model);
    std::ifstream json_file(path.substr(0, path.size() - 4) + ".json");
    const nlohmann::json j = nlohmann::json::parse(json_file);
    const double period = j.at("period").get<double>();
    EXPECT_DOUBLE_EQ(j.at("period_requested").get<double>(),
                     13.333333333333334);
    const double samples = period * std::stod(rate);
    EXPECT_NEAR(samples, std::round(samples), 1e-9);
    EXPECT_EQ(std::round(samples),
              std::round(13.333333333333334 * std::stod(rate)));
    const Eigen::Index last = log.num_samples() - 1;
    EXPECT_NEAR(log.t(last) - log.t(0), period, 1e-12 * period);
    const double qd_scale = log.qd.cwiseAbs().maxCoeff();
    const double qdd_scale = log.qdd.cwiseAbs().maxCoeff();
    for (const Eigen::Index row : {Eigen::Index{0}, last}) {
      EXPECT_LT(log.qd.row(row).cwiseAbs().maxCoeff(), 1e-12 * qd_scale)
          << "row " << row;
      EXPECT_LT(log.qdd.row(row).cwiseAbs().maxCoeff(), 1e-12 * qdd_scale)
          << "row " << row;
    }
    EXPECT_TRUE(log.q.row(last).isApprox(log.q.row(0), 1e-12));
  }
  // A whole number of samples is kept as it is, silently.
  const std::string whole = testing::UniqueTempPath("rest_whole.csv");
  const testing::ProgramRun r = testing::RunProgram(
      "excite", model_path + " -o " + whole + " --random --period 10 --rate 100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr("rounded")));
  EXPECT_EQ(ReadJointLog(whole, model).num_samples(), 1001);
}

// --home: the CSV starts and ends at home, at rest; between the moves it is
// the trajectory without --home, row for row; the clock is uniform and the
// moves keep the velocity and acceleration limits.
TEST(ExciteCli, MovesFromHomeAndBackAroundTheSameTrajectory) {
  const std::string model_path = testing::DatasetPath("panda/model.yaml");
  const RobotModel model = LoadRobotModel(model_path);
  const std::string plain = testing::UniqueTempPath("plain.csv");
  const std::string homed = testing::UniqueTempPath("homed.csv");
  ASSERT_EQ(testing::RunProgram("excite", model_path + " --random -o " + plain)
                .exit_code,
            0);
  const testing::ProgramRun r = testing::RunProgram(
      "excite",
      model_path + " --random -o " + homed + " --home 0,0,0,-1.5,0,1.5,0.7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const JointLog a = ReadJointLog(plain, model), b = ReadJointLog(homed, model);
  Eigen::VectorXd home(7);
  home << 0, 0, 0, -1.5, 0, 1.5, 0.7;
  const Eigen::Index last = b.num_samples() - 1;
  for (const Eigen::Index row : {Eigen::Index{0}, last}) {
    EXPECT_TRUE(testing::MatricesNear(b.q.row(row).transpose(), home, 1e-15));
    EXPECT_LT(b.qd.row(row).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT(b.qdd.row(row).cwiseAbs().maxCoeff(), 1e-15);
  }
  std::ifstream json_file(homed.substr(0, homed.size() - 4) + ".json");
  const nlohmann::json j = nlohmann::json::parse(json_file);
  const double from = j.at("moves_from_home").at("excitation_from").get<double>();
  const Eigen::Index A = std::llround(from * 100);
  ASSERT_GT(A, 0);
  ASSERT_EQ(b.num_samples(), a.num_samples() + 2 * A);
  EXPECT_EQ(b.q.middleRows(A, a.num_samples()), a.q);
  EXPECT_EQ(b.qd.middleRows(A, a.num_samples()), a.qd);
  EXPECT_EQ(b.qdd.middleRows(A, a.num_samples()), a.qdd);
  for (Eigen::Index k = 0; k <= last; ++k) {
    EXPECT_NEAR(b.t(k), k / 100.0, 1e-12);
    for (int i = 0; i < 7; ++i) {
      const JointLimits& l = model.joint(i).limits;
      EXPECT_LE(std::abs(b.qd(k, i)), l.qd_max);
      EXPECT_LE(std::abs(b.qdd(k, i)), l.qdd_max);
    }
  }
  // The moves are quintics: their speed peaks at 1.875 |d| / T.
  const double T = j.at("moves_from_home").at("duration").get<double>();
  const Eigen::VectorXd d = a.q.row(0).transpose() - home;
  Eigen::Index peak;
  b.qd.topRows(A).col(3).cwiseAbs().maxCoeff(&peak);
  EXPECT_NEAR(std::abs(b.qd(peak, 3)), 1.875 * std::abs(d(3)) / T,
              0.01 * std::abs(d(3)) / T);
}

// The optimised export, its coefficients JSON and its CSV: the JSON says the
// same condition number as evaluating either file, the CSV starts at the
// requested start, and the stderr shows progress.
TEST(ExciteCli, OptimisedExportEvaluatesTheSameFromCsvAndJson) {
  const std::string model = testing::DatasetPath("puma560/model.yaml");
  const std::string csv = testing::UniqueTempPath("excite_opt.csv");
  const std::string json = csv.substr(0, csv.size() - 4) + ".json";
  const testing::ProgramRun run = testing::RunProgram(
      "excite",
      model + " -o " + csv +
          " --restarts 1 --iterations 20 --start 0.5,1,-1,0,0.3,0");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, ::testing::HasSubstr("restart 1/1, iteration 10"));
  const JointLog exported = ReadJointLog(csv, testing::LoadDataset("puma560"));
  EXPECT_TRUE(testing::MatricesNear(
      exported.q.row(0),
      Eigen::RowVectorXd(
          (Eigen::RowVectorXd(6) << 0.5, 1, -1, 0, 0.3, 0).finished()),
      1e-12));
  EXPECT_TRUE(testing::MatricesNear(
      exported.qd.row(0), Eigen::RowVectorXd::Zero(6), 1e-12));
  std::ifstream in(json);
  const nlohmann::json written = nlohmann::json::parse(in);
  const double reported = written["quality"]["condition_number"];
  for (const std::string& path : {csv, json}) {
    const testing::ProgramRun evaluate =
        testing::RunProgram("excite", model + " --evaluate " + path);
    ASSERT_EQ(evaluate.exit_code, 0) << evaluate.err;
    const double evaluated =
        nlohmann::json::parse(evaluate.out)["condition_number"];
    EXPECT_NEAR(evaluated, reported, 1e-9 * reported) << path;
  }
}

TEST(ExciteCli, BadCoefficientsAndStartsAreOneLineErrors) {
  const std::string model = testing::DatasetPath("puma560/model.yaml");
  const std::string bad = testing::UniqueTempPath("bad_coefficients.json");
  std::ofstream(bad) << R"({"omega_f": 0.6, "q0": [0, 0, 0, 0, 0, 0],
      "a": [[1, 2], [1, 2], [1, 2], [1, 2], [1, 2], [1, 2]],
      "b": [[1, 2], [1, 2], [1, 2], [1, "x"], [1, 2], [1, 2]]})";
  const testing::ProgramRun evaluate =
      testing::RunProgram("excite", model + " --evaluate " + bad);
  EXPECT_EQ(evaluate.exit_code, 1);
  EXPECT_EQ(evaluate.err,
            "excite: error: " + bad +
                ": b[3][1]: expected a number, got string \"x\"\n");
  const std::string out = testing::UniqueTempPath("never.csv");
  const testing::ProgramRun start = testing::RunProgram(
      "excite", model + " -o " + out + " --start 0,-2,0,0,0,0");
  EXPECT_EQ(start.exit_code, 1);
  EXPECT_THAT(start.err,
              ::testing::HasSubstr("start: joint 'j2' expected inside its "
                                   "position limits (-0.7854, 3.927), got -2"));
  EXPECT_FALSE(std::ifstream(out).good());
}

// No design meets a floor 0.7 m up for the Panda's frames past joint 3:
// the error names the binding limit and where, says which constraint
// cannot be met even on its own (the floor; the torque limits can), and
// the closest design's JSON is written beside the output, nothing else.
TEST(ExciteCli, AnInfeasibleDesignSaysWhichConstraintCannotBeMet) {
  const std::string model = testing::DatasetPath("panda/model.yaml");
  const std::string dir = testing::UniqueTempPath("excite_infeasible");
  std::filesystem::create_directories(dir);
  const testing::ProgramRun run = testing::RunProgram(
      "excite", model + " -o " + dir + "/t.csv --floor 0.7 "
                "--workspace-from-link 4 --restarts 2 --iterations 15");
  EXPECT_EQ(run.exit_code, 1);
  using ::testing::HasSubstr;
  EXPECT_THAT(run.err, HasSubstr("still breaks the floor (at "));
  EXPECT_THAT(run.err, HasSubstr("; met on its own: the torque limits; not "
                                 "met even on its own: the floor; the "
                                 "closest design's margins are in " +
                                 dir + "/t.infeasible.json"));
  EXPECT_THAT(run.err, HasSubstr("trying the floor on its own"));
  EXPECT_EQ(testing::ListFolder(dir),
            std::vector<std::string>{"t.infeasible.json"});
  const nlohmann::json j =
      nlohmann::json::parse(testing::FileContents(dir + "/t.infeasible.json"));
  EXPECT_FALSE(j["feasible"].get<bool>());
  EXPECT_LT(j["margins_dense_grid"]["floor"].get<double>(), 0.0);
  EXPECT_FALSE(j["infeasible"]["met_on_its_own"]["the floor"].get<bool>());
  EXPECT_TRUE(
      j["infeasible"]["met_on_its_own"]["the torque limits"].get<bool>());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ident
