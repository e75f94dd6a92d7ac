#include "ident/logs/log_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>

#include <filesystem>
#include <fstream>

#include "tests/test_support.h"

namespace ident {
namespace {

using ::testing::HasSubstr;
using testing::MatricesNear;

std::string WriteLog(const std::string& name, const std::string& text) {
  const std::string path = testing::UniqueTempPath(name);
  std::ofstream(path) << text;
  return path;
}

class LogReaderTest : public ::testing::Test {
 protected:
  RobotModel planar2_ = testing::LoadDataset("planar2");
};

TEST_F(LogReaderTest, ReadsTheDefaultColumns) {
  const std::string path = WriteLog("good.csv",
                                    "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n"
                                    "0.0,0.1,0.2,1,2,10,20,5,6\n"
                                    "0.01, 0.15 ,0.25,1.5,2.5,15,25,5.5,6.5\r\n"
                                    "0.02,+0.2,3e-1,2,3,20,30,6,7\n");
  const JointLog log = ReadJointLog(path, planar2_);
  ASSERT_EQ(log.num_samples(), 3);
  EXPECT_TRUE(log.has_velocity && log.has_acceleration && log.has_torque);
  EXPECT_DOUBLE_EQ(log.t(2), 0.02);
  EXPECT_DOUBLE_EQ(log.q(1, 0), 0.15);
  EXPECT_DOUBLE_EQ(log.q(2, 1), 0.3);
  EXPECT_DOUBLE_EQ(log.qdd(1, 1), 25);
  EXPECT_DOUBLE_EQ(log.tau(2, 0), 6);
}

// A number below a double's range is its nearest double (0); one above
// it is refused, by line and column.
TEST_F(LogReaderTest, ReadsUnderflowAsItsNearestDoubleAndRefusesOverflow) {
  const std::string good = WriteLog("underflow.csv",
                                    "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n"
                                    "0,1e-400,0.2,1,2,10,20,5,6\n"
                                    "0.01,0.1,0.2,1,2,10,20,-1e-400,6\n");
  const JointLog log = ReadJointLog(good, planar2_);
  EXPECT_EQ(log.q(0, 0), 0.0);
  EXPECT_EQ(log.tau(1, 0), 0.0);
  const std::string bad = WriteLog("overflow.csv",
                                   "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n"
                                   "0,1e400,0.2,1,2,10,20,5,6\n");
  EXPECT_THROW(ReadJointLog(bad, planar2_), InputError);
}

TEST_F(LogReaderTest, MapsColumnsConvertsDegreesAndUsesASamplePeriod) {
  const std::string path =
      WriteLog("ros.csv",
               "position_0,position_1,effort_0,effort_1,comment\n"
               "90,180,1,2,7\n"
               "45,-90,3,4,8\n");
  LogFormat format;
  format.time_column = "";
  format.sample_period = 0.001;
  format.position_pattern = "position_{i0}";
  format.torque_pattern = "effort_{i0}";
  format.degrees = true;
  format.ignore_unknown_columns = true;
  const JointLog log = ReadJointLog(path, planar2_, format);
  ASSERT_EQ(log.num_samples(), 2);
  EXPECT_FALSE(log.has_velocity);
  EXPECT_DOUBLE_EQ(log.t(1), 0.001);
  EXPECT_DOUBLE_EQ(log.q(0, 0), M_PI / 2);
  EXPECT_DOUBLE_EQ(log.q(1, 1), -M_PI / 2);
  EXPECT_DOUBLE_EQ(log.tau(1, 1), 4);
}

TEST_F(LogReaderTest, AcceptsBomQuotedNamesCrlfAndTrailingBlankLines) {
  const std::string path = WriteLog(
      "bom.csv",
      "\xEF\xBB\xBF\"t\",\"q1\",q2,qd1,qd2,qdd1,qdd2,\"tau1\",tau2\r\n"
      "0,0.1,0.2,1,2,10,20,5,6\r\n"
      "0.01,0.15,0.25,1.5,2.5,15,25,5.5,6.5\r\n"
      "\r\n\n");
  const JointLog log = ReadJointLog(path, planar2_);
  ASSERT_EQ(log.num_samples(), 2);
  EXPECT_DOUBLE_EQ(log.tau(1, 0), 5.5);
}

TEST_F(LogReaderTest, RefusesAHugeLineBeforeHoldingIt) {
  // A 3 MB line: refused at 1 MiB, with the line number.
  std::string text = "t,q1,q2,tau1,tau2\n0,";
  text += std::string(3 << 20, '1');
  text += ",0,0,0\n";
  const std::string path = WriteLog("huge_line.csv", text);
  EXPECT_THAT([&] { ReadJointLog(path, planar2_); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "huge_line.csv:2: expected a line of at most 1048576 "
                  "bytes, got a longer one")));
}

TEST_F(LogReaderTest, ReadsLinesAcrossTheReadChunksUnchanged) {
  // 3 MiB of rows of growing length (the reader takes 1 MiB at a time, so
  // rows straddle chunk ends at several offsets), the last one without its
  // newline: every value comes back, in order.
  std::string text = "t,q1,q2\n";
  std::vector<double> written;
  for (int k = 0; text.size() < (3u << 20); ++k) {
    const double q = k + std::string(k % 40, '1').size() * 1e-3;
    char row[96];
    std::snprintf(row, sizeof row, "%d,%.17g,%d", k, q, k % 40);
    text += row;
    written.push_back(q);
    text += '\n';
  }
  text.pop_back();
  const JointLog log = ReadJointLog(WriteLog("chunks.csv", text), planar2_);
  ASSERT_EQ(log.num_samples(), static_cast<Eigen::Index>(written.size()));
  for (size_t k = 0; k < written.size(); ++k) {
    ASSERT_EQ(log.q(k, 0), written[k]) << "row " << k;
    ASSERT_EQ(log.q(k, 1), static_cast<double>(k % 40)) << "row " << k;
  }
}

TEST_F(LogReaderTest, RefusesALongLineAcrossAReadEnd) {
  // Rows up to 50 bytes before the first read's end (2 MiB), then a line
  // of just over 1 MiB: refused with its line number, as one inside a
  // read is; so is one that never ends.
  std::string text = "t,q1,q2\n";
  long line = 1;
  while (text.size() < (2u << 20) - 50) {
    text += std::to_string(line) + ",0,0\n";
    ++line;
  }
  const std::string expected =
      ":" + std::to_string(line + 1) +
      ": expected a line of at most 1048576 bytes, got a longer one";
  const std::string long_line =
      std::to_string(line) + "," + std::string((1u << 20) + 10, '1');
  const std::string ended = WriteLog("long.csv", text + long_line + ",0\n");
  EXPECT_THAT([&] { ReadJointLog(ended, planar2_); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("long.csv" + expected)));
  const std::string endless = WriteLog("endless.csv", text + long_line);
  EXPECT_THAT([&] { ReadJointLog(endless, planar2_); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("endless.csv" + expected)));
}

TEST_F(LogReaderTest, RefusesDevicesAndDirectories) {
  EXPECT_THAT([&] { ReadJointLog("/dev/zero", planar2_); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "/dev/zero: expected a regular file, got a character "
                  "device")));
  // A folder is read as a ROS 2 bag: one without bag files is refused.
  const std::string folder = testing::UniqueTempPath("not_a_bag");
  std::filesystem::create_directories(folder);
  std::ofstream(folder + "/notes.txt") << "no bag here\n";
  EXPECT_THAT([&] { ReadJointLog(folder, planar2_); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  folder + ": expected a log file, or a ROS 2 bag folder "
                           "(metadata.yaml, .db3 or .mcap files), got a "
                           "folder with none of them")));
}

TEST_F(LogReaderTest, ReadsInBlocks) {
  std::string text = "t,q1,q2\n";
  for (int k = 0; k < 1000; ++k) {
    text += std::to_string(0.001 * k) + "," + std::to_string(k) + ",0\n";
  }
  LogReader reader(WriteLog("blocks.csv", text), planar2_);
  JointLog block;
  Eigen::Index total = 0, blocks = 0;
  while (const Eigen::Index rows = reader.ReadBlock(300, &block)) {
    EXPECT_DOUBLE_EQ(block.q(0, 0), static_cast<double>(total));
    total += rows;
    ++blocks;
  }
  EXPECT_EQ(total, 1000);
  EXPECT_EQ(blocks, 4);
}

TEST_F(LogReaderTest, ReadsAllWhateverTheFirstCapacity) {
  std::string text = "t,q1,q2,tau1,tau2\n";
  for (int k = 0; k < 1000; ++k) {
    text += std::to_string(0.001 * k) + "," + std::to_string(k) + ",0,1," +
            std::to_string(-k) + "\n";
  }
  const std::string path = WriteLog("all.csv", text + "\n\n");
  JointLog block;
  ASSERT_EQ(LogReader(path, planar2_).ReadBlock(5000, &block), 1000);
  // Counted (the two blank lines make it 2 too many), too small (grows
  // from 1 and from 3), exact, and too large.
  for (const Eigen::Index capacity : {0, 1, 3, 1000, 1500}) {
    SCOPED_TRACE(capacity);
    const JointLog all = LogReader(path, planar2_).ReadAll(capacity);
    ASSERT_EQ(all.num_samples(), 1000);
    EXPECT_EQ(all.t, block.t);
    EXPECT_EQ(all.q, block.q);
    EXPECT_EQ(all.tau, block.tau);
    EXPECT_EQ(all.qd.rows(), 0);
    EXPECT_EQ(all.qd.cols(), 2);
  }
  LogReader reader(path, planar2_);
  EXPECT_EQ(reader.RowsLeftAtMost(), 1002);
}

TEST_F(LogReaderTest, ReadsPaddedSignedAndPlainCellsAlike) {
  // The same numbers as plain cells (read while splitting) and padded,
  // signed or CRLF-ended ones (left to the cell parser).
  const JointLog plain = ReadJointLog(
      WriteLog("plain.csv", "t,q1,q2,tau1,tau2\n0,1.5,-2,3e-3,4\n0.1,5,6,7,8\n"),
      planar2_);
  const JointLog padded = ReadJointLog(
      WriteLog("padded.csv",
               "t,q1,q2,tau1,tau2\r\n0, 1.5,-2 ,+3e-3,4\r\n0.1,5,6,7,\t8\r\n"),
      planar2_);
  EXPECT_EQ(padded.t, plain.t);
  EXPECT_EQ(padded.q, plain.q);
  EXPECT_EQ(padded.tau, plain.tau);
  EXPECT_EQ(plain.tau(0, 0), 3e-3);
  // Refused as before, naming the cell.
  for (const char* cell : {"1e999", "nan", "1.5.2", "", "0x10"}) {
    SCOPED_TRACE(cell);
    const std::string path = WriteLog(
        "bad_cell.csv", std::string("t,q1,q2,tau1,tau2\n0,1,2,3,4\n0.1,") +
                            cell + ",2,3,4\n");
    EXPECT_THAT([&] { ReadJointLog(path, planar2_); },
                ::testing::ThrowsMessage<InputError>(
                    HasSubstr(":3: column 'q1': expected a")));
  }
}

TEST_F(LogReaderTest, SizesNoArraysBeyondWhatTheBytesCouldHold) {
  // 3 rows, then 100 000 blank lines: 100 003 lines, but 5 numbers a row
  // take at least 10 bytes, so at most 10 000 rows fit in the file.
  const std::string path =
      WriteLog("blank_tail.csv", "t,q1,q2,tau1,tau2\n0,1,2,3,4\n0.1,1,2,3,4\n"
                                 "0.2,1,2,3,4\n" + std::string(100000, '\n'));
  LogReader reader(path, planar2_);
  EXPECT_LE(reader.RowsLeftAtMost(), 10100);
  EXPECT_EQ(reader.ReadAll().num_samples(), 3);
}

TEST(Tx40Recording, ReadsMotorSideAt5kHz) {
  if (!std::filesystem::exists(std::string(IDENT_SHARED_DATA_DIR) + "/tx40")) {
    GTEST_SKIP() << "the TX40 recording (../shared/data/tx40) is not beside "
                    "this checkout";
  }
  const RobotModel model = testing::LoadDataset("tx40");
  const std::string dir = std::string(IDENT_SHARED_DATA_DIR) + "/tx40/";
  LogFormat format;
  format.time_column = "";
  format.sample_period = 0.0002;  // 5 kHz
  format.position_pattern = "Joint_{i}";
  format.torque_pattern = "Joint_{i}";
  format.torque_path = dir + "curr_data.csv";
  format.motor_side = true;
  // The recording's joint zero differs from the DH zero (its README).
  format.position_offsets = {0, -M_PI / 2, M_PI / 2, 0, 0, 0};
  const JointLog log = ReadJointLog(dir + "pos_read_data.csv", model, format);
  ASSERT_EQ(log.num_samples(), 45000);
  EXPECT_NEAR(log.t(44999), 44999 * 0.0002, 1e-12);
  EXPECT_TRUE(
      MatricesNear(log.q.row(0).transpose(), Eigen::VectorXd::Zero(6), 0.05))
      << log.q.row(0);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(log.tau.col(j).cwiseAbs().maxCoeff(), 100.0) << "joint " << j + 1;
    EXPECT_GT(log.tau.col(j).cwiseAbs().maxCoeff(), 50.0) << "joint " << j + 1;
  }
}

// Malformed logs: one line naming the file, the line and the column, what
// was expected and what was found.
struct BadLogCase {
  const char* name;
  std::string text;
  std::string expected;  // after "<path>"
};

class BadLog : public ::testing::TestWithParam<BadLogCase> {};

TEST_P(BadLog, GivesOneLineNamingFileLineAndColumn) {
  const BadLogCase& c = GetParam();
  const RobotModel model = testing::LoadDataset("planar2");
  const std::string path = WriteLog(std::string(c.name) + ".csv", c.text);
  try {
    ReadJointLog(path, model);
    FAIL() << "no error for " << c.name;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, HasSubstr(path + c.expected));
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases,
    BadLog,
    ::testing::Values(
        BadLogCase{"empty",
                   "",
                   ":1: expected a header row of column names, "
                   "got an empty file"},
        BadLogCase{"no_header",
                   "0,0.1,0.2\n0.1,0.2,0.3\n",
                   ":1: expected a header row of column names, got a row of "
                   "numbers"},
        BadLogCase{"unknown_column",
                   "t,q1,q2,speed\n0,1,2,3\n",
                   ":1: column 'speed': expected a known column (t, q1..tau2), "
                   "got an unknown one"},
        BadLogCase{"duplicate_column",
                   "t,q1,q2,q1\n0,1,2,3\n",
                   ":1: column 'q1': expected unique column names, got it "
                   "twice (columns 2 and 4)"},
        BadLogCase{"too_many_joints",
                   "t,q1,q2,q3\n0,1,2,3\n",
                   ":1: column 'q3': expected 2 joints as in model 'planar2', "
                   "got a column for joint 3"},
        BadLogCase{"too_few_joints",
                   "t,q1\n0,1\n",
                   ":1: expected column 'q2' (joint 2 of 2, 'j2'), got none by that "
                   "name"},
        BadLogCase{"partial_velocities",
                   "t,q1,q2,qd1\n0,1,2,3\n",
                   ":1: expected column 'qd2' (joint 2 of 2, 'j2'), got none"},
        BadLogCase{"no_time",
                   "q1,q2\n1,2\n",
                   ":1: expected a time column 't' or a sample period "
                   "(--sample-period, or the format's sample_period), got "
                   "neither"},
        BadLogCase{"non_numeric",
                   "t,q1,q2\n0,1,2\n0.1,abc,2\n",
                   ":3: column 'q1': expected a number, got 'abc'"},
        BadLogCase{"nan",
                   "t,q1,q2\n0,1,2\n0.1,1,nan\n",
                   ":3: column 'q2': expected a finite number, got 'nan'"},
        BadLogCase{"inf",
                   "t,q1,q2\n0,1,2\n0.1,-inf,2\n",
                   ":3: column 'q1': expected a finite number, got '-inf'"},
        BadLogCase{"time_not_increasing",
                   "t,q1,q2\n0,1,2\n0.1,1,2\n0.1,1,2\n",
                   ":4: column 't': expected time to increase, got 0.1 after "
                   "0.1"},
        BadLogCase{"short_row",
                   "t,q1,q2\n0,1,2\n0.1,1\n0.2,1,2\n",
                   ":3: expected 3 columns, got 2"},
        BadLogCase{
            "long_row", "t,q1,q2\n0,1,2,4\n", ":2: expected 3 columns, got 4"},
        BadLogCase{"truncated_last_line",
                   "t,q1,q2\n0,1,2\n0.1,1",
                   ":3: truncated last line: expected 3 columns, got 2"},
        BadLogCase{"empty_cell",
                   "t,q1,q2\n0,,2\n",
                   ":2: column 'q1': expected a number, got ''"},
        BadLogCase{"header_only",
                   "t,q1,q2\n",
                   ": expected at least one data row, got only the header"}),
    [](const ::testing::TestParamInfo<BadLogCase>& info) {
      return std::string(info.param.name);
    });

TEST(BadLog, MissingFileIsNamed) {
  const RobotModel model = testing::LoadDataset("planar2");
  EXPECT_THAT([&] { ReadJointLog("/nonexistent/log.csv", model); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("/nonexistent/log.csv: cannot open the file")));
}

}  // namespace
}  // namespace ident
