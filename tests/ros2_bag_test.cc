// ROS 2 bags in: the bags rosbag2 itself wrote (../shared/ros2bags) opened
// in both storages with the topics, counts and times their metadata.yaml
// gives, and JointState bags (written here by the CDR rules, split,
// compressed) identified to the same estimate as the same samples in a CSV.
#include "ident/logs/ros2_bag.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "ident/logs/joint_state_log.h"
#include "ident/logs/measurement_simulation.h"
#include "ident/support/error.h"
#include "tests/bag_writer.h"
#include "tests/test_support.h"

namespace ident {
namespace {

namespace fs = std::filesystem;

std::string SharedBag(const std::string& relative) {
  return std::string(IDENT_SHARED_BAGS_DIR) + "/" + relative;
}

class SharedBags : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedBags, OpenWithTheTopicsCountsAndTimesOfTheirMetadata) {
  const std::string folder = SharedBag(GetParam());
  if (!fs::exists(folder)) GTEST_SKIP() << "../shared/ros2bags is not here";
  const YAML::Node info =
      YAML::LoadFile(folder + "/metadata.yaml")["rosbag2_bagfile_information"];
  const Ros2Bag bag(folder);
  EXPECT_EQ(bag.storage(), info["storage_identifier"].as<std::string>());
  ASSERT_EQ(bag.files().size(), info["relative_file_paths"].size());
  const std::vector<BagTopic> topics = bag.Topics();
  std::int64_t total = 0, first = std::numeric_limits<std::int64_t>::max(),
               last = std::numeric_limits<std::int64_t>::min();
  ASSERT_EQ(topics.size(), info["topics_with_message_count"].size());
  for (const YAML::Node& entry : info["topics_with_message_count"]) {
    const std::string name = entry["topic_metadata"]["name"].as<std::string>();
    const auto topic = std::find_if(topics.begin(), topics.end(),
                                    [&](const BagTopic& t) {
                                      return t.name == name;
                                    });
    ASSERT_NE(topic, topics.end()) << name;
    EXPECT_EQ(topic->type, entry["topic_metadata"]["type"].as<std::string>());
    EXPECT_EQ(topic->serialization_format, "cdr");
    EXPECT_EQ(topic->message_count, entry["message_count"].as<std::int64_t>());
    std::int64_t count = 0;
    bag.ForEachMessage(name, [&](std::int64_t time, const std::string&) {
      first = std::min(first, time);
      last = std::max(last, time);
      ++count;
    });
    EXPECT_EQ(count, topic->message_count) << name;
    total += count;
  }
  EXPECT_EQ(total, info["message_count"].as<std::int64_t>());
  // wbag's metadata (a fixture of rosbag2's reindexer) gives the last
  // file's start and the first file's duration, not the bag's: its times
  // are checked across the two storages below.
  if (std::string(GetParam()).find("wbag") == std::string::npos) {
    EXPECT_EQ(first,
              info["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>());
    EXPECT_EQ(last - first, info["duration"]["nanoseconds"].as<std::int64_t>());
  }
}

// The same recording in both storages: the same messages, time and bytes.
TEST(SharedBags, BothStoragesHoldTheSameMessages) {
  for (const std::string name : {"rosbag2_py/test/resources/%s/wbag",
                                 "rosbag2_py/test/resources/%s/talker",
                                 "rosbag2_tests/resources/%s/cdr_test"}) {
    SCOPED_TRACE(name);
    auto in = [&](const std::string& storage) {
      std::string path = name;
      path.replace(path.find("%s"), 2, storage);
      return SharedBag(path);
    };
    if (!fs::exists(in("sqlite3"))) GTEST_SKIP() << "no ../shared/ros2bags";
    const Ros2Bag sqlite(in("sqlite3")), mcap(in("mcap"));
    for (const BagTopic& topic : sqlite.Topics()) {
      std::vector<std::pair<std::int64_t, std::string>> a, b;
      sqlite.ForEachMessage(topic.name, [&](std::int64_t t, const std::string& d) {
        a.emplace_back(t, d);
      });
      mcap.ForEachMessage(topic.name, [&](std::int64_t t, const std::string& d) {
        b.emplace_back(t, d);
      });
      EXPECT_EQ(a.size(), static_cast<size_t>(topic.message_count));
      EXPECT_TRUE(a == b) << topic.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Rosbag2, SharedBags,
    ::testing::Values("rosbag2_tests/resources/sqlite3/cdr_test",
                      "rosbag2_tests/resources/mcap/cdr_test",
                      "rosbag2_py/test/resources/sqlite3/talker",
                      "rosbag2_py/test/resources/mcap/talker",
                      "rosbag2_py/test/resources/sqlite3/wbag",
                      "rosbag2_py/test/resources/mcap/wbag"));

TEST(SharedBags, ASplitBagWithoutMetadataIsReadByItsFileIndex) {
  const std::string folder =
      SharedBag("rosbag2_py/test/resources/mcap/reindex_test_bags/multiple_files");
  if (!fs::exists(folder)) GTEST_SKIP() << "../shared/ros2bags is not here";
  const Ros2Bag bag(folder);
  ASSERT_EQ(bag.files().size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(fs::path(bag.files()[k]).filename().string(),
              "multiple_files_" + std::to_string(k) + ".mcap");
  }
  std::int64_t total = 0;
  for (const BagTopic& t : bag.Topics()) total += t.message_count;
  EXPECT_GT(total, 0);
}

// A simulated PUMA log as JointState messages: names shuffled, an extra
// joint, a second publisher's messages (a gripper) in between.
struct JointStateLog {
  RobotModel model = testing::LoadDataset("puma560");
  JointLog log;
  std::vector<internal::JointStateMessage> messages;
};

JointStateLog MakeLog() {
  JointStateLog out;
  const RobotModel& model = out.model;
  const JointLog trajectory =
      testing::FourierTrajectory(model, 10.0, 200.0, 5, 3);
  MeasurementNoise noise;
  noise.torque_sigma = Eigen::VectorXd::Constant(6, 0.2);
  noise.position_sigma = Eigen::VectorXd::Constant(6, 1e-5);
  out.log = SimulateMeasurements(model, *model.parameters(), trajectory, {},
                                 noise)
                .log;
  JointLog& log = out.log;
  log.has_acceleration = false;  // JointState has none
  const std::int64_t epoch = 1700000000LL * 1000000000;
  const std::vector<int> order = {3, 0, 5, 1, 4, 2};
  for (Eigen::Index k = 0; k < log.num_samples(); ++k) {
    const std::int64_t ns = k * 5000000;  // 200 Hz
    log.t(k) = static_cast<double>(ns) * 1e-9;  // as the bag reader counts
    internal::JointStateMessage m;
    m.stamp = epoch + ns;
    for (int j : order) {
      m.name.push_back(model.joint(j).name);
      m.position.push_back(log.q(k, j));
      m.velocity.push_back(log.qd(k, j));
      m.effort.push_back(log.tau(k, j));
    }
    m.name.push_back("gripper");
    m.position.push_back(0.01);
    m.velocity.push_back(0);
    m.effort.push_back(0);
    out.messages.push_back(m);
    if (k % 50 == 7) {
      internal::JointStateMessage gripper;
      gripper.stamp = epoch + ns + 1000;
      gripper.name = {"finger_left"};
      gripper.position = {0.02};
      out.messages.push_back(gripper);
    }
  }
  return out;
}

// The estimate's base parameters and their std from a report.
std::vector<double> Estimate(const std::string& report) {
  std::vector<double> out;
  const nlohmann::json json = testing::ReadJson(report);  // outlives the loop
  for (const auto& p : json["base_parameters"]) {
    out.push_back(p["value"].get<double>());
    out.push_back(p["std"].get<double>());
  }
  return out;
}

TEST(JointStateBags, IdentifyToTheEstimateOfTheSameSamplesInACsv) {
  const JointStateLog data = MakeLog();
  const std::string model = testing::DatasetPath("puma560/model.yaml");
  const std::string csv = testing::UniqueTempPath("bag_twin.csv");
  WriteLogCsv(csv, data.log);
  const std::string args = " --model " + model + " --derive --cutoff 5 -o ";
  const testing::ProgramRun reference = testing::RunProgram(
      "identify", csv + args + testing::UniqueTempPath("bag_csv_out"));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  const std::vector<double> expected =
      Estimate(testing::UniqueTempPath("bag_csv_out") + "/report.json");
  struct Case {
    const char* name;
    testing::BagWriteOptions options;
    bool single_file;  // the bag named by its one file
  };
  std::vector<Case> cases(5);
  cases[0] = {"sqlite", {}, false};
  cases[0].options.storage = "sqlite3";
  cases[1] = {"sqlite_split", {}, false};
  cases[1].options.storage = "sqlite3";
  cases[1].options.files = 3;
  cases[2] = {"mcap_zstd_split", {}, false};
  cases[2].options.compression = "zstd";
  cases[2].options.files = 3;
  cases[3] = {"mcap_lz4_split_no_metadata", {}, false};
  cases[3].options.compression = "lz4";
  cases[3].options.files = 2;
  cases[3].options.metadata = false;
  cases[4] = {"mcap_plain_file", {}, true};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string dir = testing::UniqueTempPath(std::string("bag_") + c.name);
    const std::vector<std::string> files =
        testing::WriteJointStateBag(dir, data.messages, c.options);
    const std::string out = testing::UniqueTempPath(std::string("bag_out_") + c.name);
    const testing::ProgramRun run = testing::RunProgram(
        "identify", (c.single_file ? files.front() : dir) + args + out);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const std::vector<double> got = Estimate(out + "/report.json");
    ASSERT_EQ(got.size(), expected.size());
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_NEAR(got[k], expected[k], 1e-12 * std::max(1.0, std::abs(expected[k])))
          << (k % 2 ? "std " : "value ") << k / 2;
    }
  }
}

TEST(JointStateBags, RefuseWhatTheyCannotBe) {
  JointStateLog data = MakeLog();
  data.messages.resize(200);
  const RobotModel& model = data.model;
  auto message_of = [&](const std::string& dir, const char* topic) {
    try {
      ReadRos2BagLog(dir, model, topic);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A truncated MCAP chunk.
  {
    const std::string dir = testing::UniqueTempPath("bag_cut");
    testing::BagWriteOptions o;
    o.compression = "zstd";
    const std::string file = testing::WriteJointStateBag(dir, data.messages, o)[0];
    fs::resize_file(file, fs::file_size(file) / 2);
    EXPECT_NE(message_of(dir, "").find("cut short"), std::string::npos)
        << message_of(dir, "");
  }
  // A bag without the topic asked for, with the bag's own.
  {
    const std::string dir = testing::UniqueTempPath("bag_topic");
    testing::WriteJointStateBag(dir, data.messages, {});
    EXPECT_NE(message_of(dir, "/joint_state").find(
                  "--topic /joint_state: expected a topic of the bag, got "
                  "none by that name; nearest: '/joint_states'"),
              std::string::npos)
        << message_of(dir, "/joint_state");
  }
  // A JointState whose names lack a joint of the model.
  {
    std::vector<internal::JointStateMessage> messages = data.messages;
    messages[10].name[2] = "j9";
    const std::string dir = testing::UniqueTempPath("bag_names");
    testing::WriteJointStateBag(dir, messages, {});
    EXPECT_NE(message_of(dir, "").find("/joint_states message 10: expected "
                                       "joint 'j6' of the model among its "
                                       "names, got [j4, j1, j9, j2, j5, j3, "
                                       "gripper]"),
              std::string::npos)
        << message_of(dir, "");
  }
  // A split bag with a file missing.
  {
    const std::string dir = testing::UniqueTempPath("bag_missing");
    testing::BagWriteOptions o;
    o.files = 3;
    const std::vector<std::string> files =
        testing::WriteJointStateBag(dir, data.messages, o);
    fs::remove(files[1]);
    EXPECT_NE(message_of(dir, "").find("(a split bag with a file missing)"),
              std::string::npos)
        << message_of(dir, "");
    fs::remove(fs::path(dir) / "metadata.yaml");  // and without metadata
    EXPECT_NE(message_of(dir, "").find("numbered without a gap"),
              std::string::npos)
        << message_of(dir, "");
  }
}

}  // namespace
}  // namespace ident
