// The README's split across hosts, followed verbatim by scripts/split_hosts_demo in network namespaces
// (base station and master in the root namespace, simulator and onboard loop in one namespace each,
// each host with its own address and ROS_IP), in lockstep across the hosts (--lockstep): the default
// grasp, seed 0, must fly within the single-host pipeline bounds, and the onboard loop never enters its
// failsafe. In real time this flight's verdict depended on the machine's load and on when the noise met the
// maneuver (closure 17.6 mm once, against the 15 mm bound; 6.0 mm in lockstep, as on one host).
// Needs root; skipped with a message elsewhere.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

namespace {

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(SplitHosts, TheReadmeWalkThroughFliesTheDefaultGraspOnThreeHosts) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root for network namespaces: not run";
  if (std::system("ip netns list > /dev/null 2>&1") != 0) GTEST_SKIP() << "ip netns does not work here: not run";
  const char* ros_home = std::getenv("ROS_HOME");
  const std::string logs = std::string(ros_home ? ros_home : "/tmp") + "/test_split_hosts";
  const std::string report = logs + ".txt";
  const std::string command = std::string(SPLIT_HOSTS_SCRIPT) + " --lockstep --seed 0 --logs " + logs + " > " + report + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string text = readFile(report);
  ASSERT_EQ(status, 0) << text;
  std::smatch m;
  const std::regex grasp(
      R"(grasp 1/1 \[pick\]: SUCCESS \(holding\), max closure error ([0-9.]+) mm, RMS tracking ([0-9.]+) mm, .*rotors at a limit ([0-9.]+) s)");
  ASSERT_TRUE(std::regex_search(text, m, grasp)) << text;
  EXPECT_LT(std::stod(m[1]), 15.0) << "max gripper error during the closure [mm]\n" << text;
  EXPECT_LT(std::stod(m[2]), 20.0) << "RMS tracking error [mm]\n" << text;
  EXPECT_LE(std::stod(m[3]), 0.01) << "time at a rotor limit [s]\n" << text;
  const std::string onboard = readFile(logs + "/onboard.log");
  EXPECT_FALSE(onboard.empty()) << "no onboard host log";
  EXPECT_EQ(onboard.find("FAILSAFE"), std::string::npos) << "in lockstep the onboard loop never starves:\n" << onboard;
  EXPECT_NE(onboard.find("mode tracking"), std::string::npos) << onboard;
}

}  // namespace
