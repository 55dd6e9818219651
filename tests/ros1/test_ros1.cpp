// The ROS 1 plugins (mirror plugins/ros1 and robots/baxter_ros). The tests start their own
// master (rosmaster --core) on a free localhost port, write a bag from a PicoFlexx recording
// (the real ones when found, else a simulated PicoFlexx frame, and they say which), and check
// what crease publishes and what it commands a fake Baxter node to do.
#include <cloud_io.hpp>
#include <crease/error.hpp>
#include <crease/registry.hpp>
#include <crease/ros1/bag.hpp>
#include <crease/ros1/conversions.hpp>
#include <crease/ros1/node.hpp>

#include <baxter_core_msgs/EndEffectorCommand.h>
#include <baxter_core_msgs/JointCommand.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <ros/ros.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

/// A child process with its output in a log file; killed when it goes out of scope.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const fs::path& log) : log_(log) {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  ~Process() {
    if (pid_ > 0 && !done_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  /// The exit code, or -1 if it was still running after `timeout_s` (then it is killed).
  int wait(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        done_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    done_ = true;
    return -1;
  }
  void interrupt() { kill(pid_, SIGINT); }
  std::string log() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  fs::path log_;
};

int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  close(s);
  return port;
}

std::string which(const std::string& exe) {
  const char* path = std::getenv("PATH");
  std::stringstream in(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(in, dir, ':');)
    if (fs::exists(fs::path(dir) / exe)) return (fs::path(dir) / exe).string();
  return "";
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

const fs::path kTmp = fs::temp_directory_path() / ("crease_ros1_tests_" + std::to_string(getpid()));

/// The recording the bags are written from: the first real bin recording, else a simulated frame.
struct Recording {
  std::vector<fs::path> clouds;
  std::string what;
};
const Recording& recording() {
  static Recording r = [] {
    Recording out;
    fs::path data = std::getenv("CREASE_DATA") ? fs::path(std::getenv("CREASE_DATA")) : fs::path(CREASE_SOURCE_DIR) / ".." / "shared" / "data";
    if (fs::exists(data / "picoflexx" / "bin" / "bin_1.pcd")) {
      out.clouds = {data / "picoflexx" / "bin" / "bin_1.pcd", data / "picoflexx" / "bin" / "bin_2.pcd"};
      out.what = "the real PicoFlexx recordings bin_1, bin_2";
    } else {
      const fs::path scene = kTmp / "sim_scene";
      Process sim({CREASE_EXE, "sim", "--scene", "bin", "--cloth", "towel", "--seed", "3", "--output", scene.string()}, kTmp / "sim.log");
      if (sim.wait(300) != 0) throw std::runtime_error("crease sim failed: " + sim.log());
      out.clouds = {scene / "cloud.pcd"};
      out.what = "a simulated PicoFlexx frame (no real recordings found: set CREASE_DATA)";
    }
    return out;
  }();
  return r;
}

fs::path bag_of_recording() {
  static fs::path bag = [] {
    const fs::path p = kTmp / "recording.bag";
    std::vector<crease::Cloud> clouds;
    for (const auto& c : recording().clouds) clouds.push_back(crease::io::read_cloud(c.string()));
    crease::ros1::write_bag(p.string(), clouds, crease::ros1::picoflexx_camera(), {});
    return p;
  }();
  return bag;
}

/// result.json of the bin picking pipeline on recording cloud i, read from its file.
json reference_result(std::size_t i) {
  const fs::path out = kTmp / ("reference_" + std::to_string(i));
  if (!fs::exists(out / "result.json")) {
    Process run({CREASE_EXE, "run", (fs::path(CREASE_SOURCE_DIR) / "pipelines/bin_picking.yaml").string(), "--input",
                 recording().clouds.at(i).string(), "--output", out.string(), "--quiet"}, kTmp / ("reference_" + std::to_string(i) + ".log"));
    if (run.wait(180) != 0) throw std::runtime_error("the reference run failed: " + run.log());
  }
  return read_json(out / "result.json");
}

/// One master for the whole suite, on a free port; the test process is a node of it too.
class Ros1 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::create_directories(kTmp);
    if (which("rosmaster").empty()) {
      skip_reason_ = "rosmaster not found (apt-get install ros-core; scripts/install-deps.sh does)";
      return;
    }
    const int port = free_port();
    uri_ = "http://127.0.0.1:" + std::to_string(port);
    setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    setenv("ROS_HOME", kTmp.c_str(), 1);
    setenv("ROS_LOG_DIR", (kTmp / "log").c_str(), 1);
    master_ = new Process({"rosmaster", "--core", "-p", std::to_string(port)}, kTmp / "master.log");
    crease::ros1::node(30);  // waits for the master
  }
  static void TearDownTestSuite() {
    delete master_;
    master_ = nullptr;
  }
  void SetUp() override {
    if (!skip_reason_.empty()) GTEST_SKIP() << skip_reason_;
  }
  static inline Process* master_ = nullptr;
  static inline std::string uri_, skip_reason_;
};

/// Collects the messages of one topic.
template <class Msg>
struct Listener {
  explicit Listener(const std::string& topic) {
    sub = crease::ros1::node().subscribe<Msg>(topic, 10, [this](const boost::shared_ptr<const Msg>& m) {
      std::lock_guard<std::mutex> lock(mutex);
      got.push_back(*m);
    });
  }
  std::vector<Msg> messages() {
    std::lock_guard<std::mutex> lock(mutex);
    return got;
  }
  bool wait_for(std::size_t n, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (messages().size() < n && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return messages().size() >= n;
  }
  ros::Subscriber sub;
  std::mutex mutex;
  std::vector<Msg> got;
};

void expect_pose_is_grasp(const geometry_msgs::PoseStamped& pose, const json& grasp) {
  ASSERT_FALSE(grasp.is_null());
  EXPECT_NEAR(pose.pose.position.x, grasp["position"][0].get<double>(), 1e-9);
  EXPECT_NEAR(pose.pose.position.y, grasp["position"][1].get<double>(), 1e-9);
  EXPECT_NEAR(pose.pose.position.z, grasp["position"][2].get<double>(), 1e-9);
  EXPECT_NEAR(pose.pose.orientation.x, grasp["orientation_xyzw"][0].get<double>(), 1e-9);
  EXPECT_NEAR(pose.pose.orientation.y, grasp["orientation_xyzw"][1].get<double>(), 1e-9);
  EXPECT_NEAR(pose.pose.orientation.z, grasp["orientation_xyzw"][2].get<double>(), 1e-9);
  EXPECT_NEAR(pose.pose.orientation.w, grasp["orientation_xyzw"][3].get<double>(), 1e-9);
}

std::vector<double> observation_joints() {
  auto& reg = crease::Registry::instance();
  for (const auto& p : reg.load("baxter_ros").info.params)
    if (p.name == "observe_joints") return std::get<std::vector<double>>(*p.default_value);
  throw std::runtime_error("baxter_ros declares no observe_joints");
}

std::string joined(const std::vector<double>& q) {
  std::string s;
  for (double v : q) s += (s.empty() ? "" : ",") + std::to_string(v);
  return s;
}

}  // namespace

// ---------------------------------------------------------------- messages, without a master

TEST(Ros1Messages, BaxterMessagesHaveTheSdkChecksums) {
  // The checksums of RethinkRobotics/baxter_common's messages: a real Baxter accepts only these.
  EXPECT_STREQ(ros::message_traits::MD5Sum<baxter_core_msgs::JointCommand>::value(), "19bfec8434dd568ab3c633d187c36f2e");
  EXPECT_STREQ(ros::message_traits::MD5Sum<baxter_core_msgs::EndEffectorCommand>::value(), "c003234e90416f2ca02ac7837c42cbb7");
  EXPECT_STREQ(ros::message_traits::DataType<baxter_core_msgs::JointCommand>::value(), "baxter_core_msgs/JointCommand");
  EXPECT_EQ(baxter_core_msgs::JointCommand::VELOCITY_MODE, 2);
  EXPECT_EQ(baxter_core_msgs::EndEffectorCommand::CMD_GRIP, "grip");
}

TEST(Ros1Messages, PointCloud2RoundTripKeepsTheDriverLayout) {
  crease::Cloud c;
  c.width = 4, c.height = 3;
  for (int i = 0; i < 12; ++i) {
    c.points.emplace_back(0.01f * i, -0.02f * i, 0.5f + 0.001f * i);
    c.noise.push_back(0.001f * i);
    c.intensity.push_back(100.f + i);
    c.gray.push_back(float(10 * i));
  }
  c.points[5].setConstant(std::numeric_limits<float>::quiet_NaN());
  c.frame_id = "pico_flexx_optical_frame";
  c.stamp_s = 12.5;
  const sensor_msgs::PointCloud2 msg = crease::ros1::to_point_cloud2(c);
  // pico_flexx_driver's layout: x y z noise float32, intensity uint16, gray uint8, 19 bytes.
  EXPECT_EQ(msg.point_step, 19u);
  EXPECT_EQ(msg.width, 4u);
  EXPECT_EQ(msg.height, 3u);
  ASSERT_EQ(msg.fields.size(), 6u);
  EXPECT_EQ(msg.fields[4].name, "intensity");
  EXPECT_EQ(msg.fields[4].offset, 16u);
  EXPECT_EQ(msg.fields[4].datatype, sensor_msgs::PointField::UINT16);
  EXPECT_EQ(msg.fields[5].offset, 18u);
  const crease::Cloud back = crease::ros1::from_point_cloud2(msg, "test");
  ASSERT_EQ(back.size(), c.size());
  EXPECT_EQ(back.height, 3u);
  EXPECT_EQ(back.frame_id, c.frame_id);
  EXPECT_DOUBLE_EQ(back.stamp_s, 12.5);
  EXPECT_FALSE(back.valid(5));
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (i == 5) continue;
    EXPECT_EQ(back.points[i], c.points[i]);
    EXPECT_EQ(back.noise[i], c.noise[i]);
    EXPECT_EQ(back.intensity[i], c.intensity[i]);
    EXPECT_EQ(back.gray[i], c.gray[i]);
  }
}

TEST(Ros1Messages, MalformedPointCloud2IsRefusedWithTheReason) {
  crease::Cloud c;
  c.width = 2, c.height = 2;
  c.points.assign(4, Eigen::Vector3f(0, 0, 0.5f));
  const sensor_msgs::PointCloud2 good = crease::ros1::to_point_cloud2(c);
  auto refused = [](sensor_msgs::PointCloud2 m, const std::string& expect) {
    try {
      crease::ros1::from_point_cloud2(m, "/pico_flexx/points seq 7");
      ADD_FAILURE() << "accepted a cloud that should fail with: " << expect;
    } catch (const crease::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("seq 7"), std::string::npos) << e.what();
    }
  };
  auto no_z = good;
  no_z.fields[2].name = "depth";
  refused(no_z, "no 'z' field (fields: x y depth noise intensity gray)");
  auto short_data = good;
  short_data.data.resize(good.data.size() - 1);
  refused(short_data, "data holds");
  auto big = good;
  big.is_bigendian = true;
  refused(big, "big-endian");
  auto wrong_type = good;
  wrong_type.fields[0].datatype = sensor_msgs::PointField::FLOAT64;
  refused(wrong_type, "field 'x' has datatype 8");
  auto outside = good;
  outside.fields[5].offset = 19;
  refused(outside, "field 'gray' lies outside the point");
  auto empty = good;
  empty.width = 0;
  refused(empty, "empty cloud");
  crease::Cloud nan = c;
  for (auto& p : nan.points) p.setConstant(std::numeric_limits<float>::quiet_NaN());
  refused(crease::ros1::to_point_cloud2(nan), "no finite point");
}

// ---------------------------------------------------------------- bags

TEST(Ros1Bag, BagSourceGivesTheSameGraspAsTheRecordingFile) {
  // The recording written into a bag and read back by the `rosbag` sensor gives, frame by
  // frame, the grasp that the same cloud gives from its PCD file.
  fs::create_directories(kTmp);
  const fs::path bag = bag_of_recording();
  std::cout << "[ bag of " << recording().what << " ]\n";
  const fs::path out = kTmp / "bag_only";
  Process run({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/bag_only.yaml").string(), "--input", bag.string(),
               "--output", out.string(), "--quiet"}, kTmp / "bag_only.log");
  ASSERT_EQ(run.wait(180), 0) << run.log();
  const std::size_t frames = recording().clouds.size();
  for (std::size_t i = 0; i < frames; ++i) {
    const json from_bag = read_json(frames == 1 ? out / "result.json" : out / ("recording_" + std::to_string(i)) / "result.json");
    const json from_file = reference_result(i);
    ASSERT_EQ(from_bag["status"], "ok") << from_bag.dump();
    EXPECT_EQ(from_bag["frame_id"], "pico_flexx_optical_frame");
    ASSERT_FALSE(from_file["grasp"].is_null());
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(from_bag["grasp"]["position"][k].get<double>(), from_file["grasp"]["position"][k].get<double>(), 1e-9);
    EXPECT_EQ(from_bag["candidates"].size(), from_file["candidates"].size());
  }
}

TEST(Ros1Bag, BagWithoutTheTopicIsRefusedListingItsTopics) {
  fs::create_directories(kTmp);
  crease::Cloud c;
  c.width = 2, c.height = 2;
  c.points.assign(4, Eigen::Vector3f(0, 0, 0.5f));
  const fs::path bag = kTmp / "other_topic.bag";
  crease::ros1::BagOptions o;
  o.topic = "/camera/depth/points";
  crease::ros1::write_bag(bag.string(), {c}, std::nullopt, o);
  Process run({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/bag_baxter.yaml").string(), "--input", bag.string(),
               "--output", (kTmp / "other_topic").string(), "--quiet"}, kTmp / "other_topic.log");
  EXPECT_NE(run.wait(60), 0);
  const std::string log = run.log();
  EXPECT_NE(log.find("has no topic /pico_flexx/points"), std::string::npos) << log;
  EXPECT_NE(log.find("/camera/depth/points (sensor_msgs/PointCloud2)"), std::string::npos) << log;
  std::ofstream(kTmp / "not_a.bag") << "this is not a bag\n";
  Process bad({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/bag_baxter.yaml").string(), "--input",
               (kTmp / "not_a.bag").string(), "--output", (kTmp / "not_a").string(), "--quiet"}, kTmp / "not_a.log");
  EXPECT_NE(bad.wait(60), 0);
  EXPECT_NE(bad.log().find("cannot read bag '" + (kTmp / "not_a.bag").string() + "'"), std::string::npos) << bad.log();
}

// ---------------------------------------------------------------- with a master

TEST_F(Ros1, BagReplayPublishesTheGraspOfTheRecording) {
  const fs::path bag = bag_of_recording();
  std::cout << "[ bag of " << recording().what << " ]\n";
  Listener<geometry_msgs::PoseStamped> grasps("/crease/grasp");
  Listener<geometry_msgs::PoseArray> candidates("/crease/grasp_candidates");
  const fs::path out = kTmp / "bag_publish";
  Process run({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/bag_publish.yaml").string(), "--input", bag.string(),
               "--output", out.string(), "--quiet"}, kTmp / "bag_publish.log");
  ASSERT_EQ(run.wait(180), 0) << run.log();
  const std::size_t frames = recording().clouds.size();
  ASSERT_TRUE(grasps.wait_for(frames, 10)) << grasps.messages().size() << " of " << frames << " grasps\n" << run.log();
  ASSERT_TRUE(candidates.wait_for(frames, 10));
  for (std::size_t i = 0; i < frames; ++i) {
    const fs::path result = frames == 1 ? out / "result.json" : out / ("recording_" + std::to_string(i)) / "result.json";
    ASSERT_TRUE(fs::exists(result)) << result;
    const json r = read_json(result);
    ASSERT_EQ(r["status"], "ok") << r.dump();
    const auto g = grasps.messages()[i];
    EXPECT_EQ(g.header.frame_id, "pico_flexx_optical_frame");
    EXPECT_NEAR(g.header.stamp.toSec(), 1.0 + 0.2 * double(i), 1e-6);  // the bag's stamps, 5 Hz
    expect_pose_is_grasp(g, r["grasp"]);
    EXPECT_EQ(candidates.messages()[i].poses.size(), r["candidates"].size());
    EXPECT_GT(r["candidates"].size(), 0u);
  }
}

TEST_F(Ros1, LiveTopicAnswersAPlayedBagWithTheSameGraspAsTheBag) {
  // `rosbag play` (the ROS tool) plays the bag the test wrote into a live pipeline, which must
  // answer the first frame with the grasp that the bag source gives for it.
  if (which("rosbag").empty()) GTEST_SKIP() << "rosbag (python3-rosbag) not found";
  const fs::path bag = bag_of_recording();
  std::cout << "[ bag of " << recording().what << " ]\n";
  Listener<geometry_msgs::PoseStamped> grasps("/crease/grasp");
  const fs::path out = kTmp / "live";
  Process run({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/live_publish.yaml").string(), "--output",
               out.string(), "--quiet"}, kTmp / "live.log");
  // Play once crease has subscribed to both topics (the PointCloud2 and the CameraInfo).
  Process play({"rosbag", "play", "--wait-for-subscribers", "--quiet", bag.string()}, kTmp / "play.log");
  ASSERT_EQ(play.wait(120), 0) << play.log();
  ASSERT_EQ(run.wait(180), 0) << run.log();
  ASSERT_TRUE(grasps.wait_for(1, 10)) << run.log();
  const json live = read_json(out / "result.json");
  ASSERT_EQ(live["status"], "ok") << live.dump();
  expect_pose_is_grasp(grasps.messages().back(), live["grasp"]);
  // The same cloud from its PCD file: the frame the pipeline took is the one its stamp names
  // (the newest when it asked; frames are 0.2 s apart from 1 s).
  const double stamp = grasps.messages().back().header.stamp.toSec();
  const auto frame = static_cast<std::size_t>(std::lround((stamp - 1.0) / 0.2));
  ASSERT_LT(frame, recording().clouds.size()) << "stamp " << stamp;
  const json reference = reference_result(frame);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(live["grasp"]["position"][k].get<double>(), reference["grasp"]["position"][k].get<double>(), 1e-9);
}

TEST_F(Ros1, BaxterDriverExecutesTheGraspWithinTheLimits) {
  const fs::path bag = bag_of_recording();
  const fs::path report = kTmp / "fake_baxter_exec.json";
  Process baxter({CREASE_FAKE_BAXTER, "--joints", joined(observation_joints()), "--report", report.string()}, kTmp / "fake_baxter_exec.log");
  const fs::path out = kTmp / "baxter_exec";
  Process run({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/bag_baxter.yaml").string(), "--input", bag.string(),
               "--output", out.string(), "--quiet"}, kTmp / "baxter_exec.log");
  ASSERT_EQ(run.wait(300), 0) << run.log() << baxter.log();
  baxter.interrupt();
  ASSERT_EQ(baxter.wait(20), 0) << baxter.log();
  const json r = read_json(out / "result.json");
  ASSERT_EQ(r["status"], "ok") << r.dump();
  const json& exec = r["reports"]["execute.execution"];
  EXPECT_EQ(exec["reachable"], 1) << exec.dump();
  const json f = read_json(report);
  // Commanded at 100 Hz through pre-grasp, grasp and lift, every command within the limits.
  EXPECT_GT(f["commands"].get<long>(), 100 * 2) << f.dump();
  EXPECT_EQ(f["mode_violations"], 0) << f.dump();
  EXPECT_EQ(f["name_violations"], 0) << f.dump();
  EXPECT_EQ(f["speed_violations"], 0) << f.dump();
  EXPECT_EQ(f["position_violations"], 0) << f.dump();
  EXPECT_LE(f["max_speed_ratio"].get<double>(), 1.0);
  EXPECT_EQ(f["gripper"], json({"grip", "release"})) << f.dump();
  // The fake arm ended where the controller's own record of the motion ends: the lift.
  std::ifstream csv(out / "execute_trajectory.csv");
  ASSERT_TRUE(csv) << "the planner wrote no execute_trajectory.csv";
  {
    std::string line, last;
    while (std::getline(csv, line))
      if (!line.empty()) last = line;
    std::stringstream in(last);
    std::vector<double> row;
    for (std::string x; std::getline(in, x, ',');) row.push_back(std::stod(x));
    ASSERT_GE(row.size(), 8u);
    for (int j = 0; j < 7; ++j) EXPECT_NEAR(f["final_joints"][j].get<double>(), row[std::size_t(j) + 1], 0.03) << "joint " << j;
  }
}

TEST_F(Ros1, BaxterDriverClampsSpeedsAndStopsAtJointLimits) {
  // The driver, not only the controller, keeps the limits: drive it straight at them.
  const std::vector<double> q0 = observation_joints();
  const fs::path report = kTmp / "fake_baxter_limits.json";
  Process baxter({CREASE_FAKE_BAXTER, "--joints", joined(q0), "--report", report.string()}, kTmp / "fake_baxter_limits.log");
  auto& reg = crease::Registry::instance();
  auto robot = reg.load("baxter_ros").create_robot();
  robot->configure(crease::ParamValues::defaults(reg.load("baxter_ros").info.params));
  {
    auto driver = robot->driver(Eigen::Map<const Eigen::VectorXd>(q0.data(), 7));
    const auto& arm = driver->model();
    // 1. Ten times every joint's speed limit, for 0.2 s: sent at the limit.
    Eigen::VectorXd fast(7);
    for (int j = 0; j < 7; ++j) fast[j] = (j % 2 ? -10 : 10) * arm.joints[std::size_t(j)].max_velocity;
    for (int k = 0; k < 20; ++k) driver->send_joint_velocities(fast), driver->wait_period();
    // 2. Joint e1 (index 3) toward its upper limit at 1 rad/s for long enough to pass it twice.
    const auto& e1 = arm.joints[3];
    const double needed = (e1.upper - driver->joint_positions()[3]) / 1.0;
    Eigen::VectorXd up = Eigen::VectorXd::Zero(7);
    up[3] = 1.0;
    for (int k = 0; k < int(2 * needed * 100) + 50; ++k) driver->send_joint_velocities(up), driver->wait_period();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_NEAR(driver->joint_positions()[3], e1.upper, 0.02);
    driver->set_gripper(true);
    EXPECT_TRUE(driver->gripper_closed());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  baxter.interrupt();
  ASSERT_EQ(baxter.wait(20), 0) << baxter.log();
  const json f = read_json(report);
  EXPECT_EQ(f["speed_violations"], 0) << f.dump();
  EXPECT_EQ(f["position_violations"], 0) << f.dump();
  EXPECT_NEAR(f["max_speed_ratio"].get<double>(), 1.0, 1e-9) << "commands reach the limit, not beyond";
  EXPECT_GE(f["min_limit_margin_rad"].get<double>(), -1e-9);
  EXPECT_EQ(f["gripper"], json({"grip"}));
}

TEST_F(Ros1, BaxterDriverRefusesAnArmAwayFromTheObservationPose) {
  std::vector<double> q = observation_joints();
  q[1] += 0.3;  // the shoulder 0.3 rad off
  Process baxter({CREASE_FAKE_BAXTER, "--joints", joined(q), "--report", (kTmp / "fake_baxter_away.json").string()}, kTmp / "fake_baxter_away.log");
  const fs::path bag = bag_of_recording();
  Process run({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/bag_baxter.yaml").string(), "--input", bag.string(),
               "--output", (kTmp / "baxter_away").string(), "--quiet"}, kTmp / "baxter_away.log");
  EXPECT_NE(run.wait(300), 0);
  const std::string log = run.log();
  EXPECT_NE(log.find("the arm is not where the frame was taken from: right_s1"), std::string::npos) << log;
  baxter.interrupt();
  ASSERT_EQ(baxter.wait(20), 0);
  EXPECT_EQ(read_json(kTmp / "fake_baxter_away.json")["commands"], 0) << "no command before the check";
}

TEST_F(Ros1, NoBaxterMeansAClearErrorNamingTheTopic) {
  const fs::path bag = bag_of_recording();
  Process run({CREASE_EXE, "run", (fs::path(CREASE_FIXTURES) / "pipelines/ros/bag_baxter.yaml").string(), "--input", bag.string(),
               "--output", (kTmp / "no_baxter").string(), "--quiet"}, kTmp / "no_baxter.log");
  EXPECT_NE(run.wait(300), 0);
  EXPECT_NE(run.log().find("no joint state with right_s0 right_s1 right_e0 right_e1 right_w0 right_w1 right_w2 on /robot/joint_states"),
            std::string::npos)
      << run.log();
}

TEST_F(Ros1, ShippedRosDescriptorsValidate) {
  // Validation configures every stage: with a master up, the live and Baxter descriptors and the
  // bag one (on a bag) are accepted as shipped.
  const fs::path dir = fs::path(CREASE_SOURCE_DIR) / "pipelines/ros";
  for (const char* name : {"bin_picking_live.yaml", "bin_picking_baxter.yaml"}) {
    Process v({CREASE_EXE, "validate", (dir / name).string()}, kTmp / (std::string(name) + ".log"));
    EXPECT_EQ(v.wait(60), 0) << name << ": " << v.log();
  }
  Process v({CREASE_EXE, "validate", (dir / "bin_picking_rosbag.yaml").string(), "--input", bag_of_recording().string()},
            kTmp / "validate_rosbag.log");
  EXPECT_EQ(v.wait(60), 0) << v.log();
}

TEST(Ros1NoMaster, LiveSourceWithoutAMasterSaysWhereItLooked) {
  fs::create_directories(kTmp);
  Process v({"env", "ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(free_port()), CREASE_EXE, "validate",
             (fs::path(CREASE_SOURCE_DIR) / "pipelines/ros/bin_picking_live.yaml").string()},
            kTmp / "no_master.log");
  EXPECT_EQ(v.wait(120), 2);
  EXPECT_NE(v.log().find("no ROS master answers at http://127.0.0.1:"), std::string::npos) << v.log();
  EXPECT_NE(v.log().find("bin_picking_live.yaml:10:3: stage 'source' (ros_topic)"), std::string::npos) << v.log();
}
