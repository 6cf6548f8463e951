// Lockstep makes a seed repeat a flight: `repeat_seed` flies moving_target_turns (a target that moves on
// its own and turns, tracked and re-planned for in flight: fixed re-plans fall back to local ones, whose
// budget binds) twice with seed 5 in lockstep, each run on a master of its own, and compares the bags:
// every ground-truth sample of vehicle and target, every rotor command and the MissionResult (the
// planner's wall-clock times aside) must be the same. In lockstep a re-plan's budget is counted in
// evaluations (ReplanParams::replan_evaluations): with the 40 ms wall budget such flights differed by mm.
// The first run has a process per node, the second the nodelets of one process (grasp_demo.launch's
// `nodelets`, the default in lockstep): how the nodes are hosted must not change the flight either.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace {

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(RepeatSeed, TwoLockstepRunsOfOneSeedFlyTheSameFlight) {
  const char* ros_home = std::getenv("ROS_HOME");
  const std::string dir = std::string(ros_home ? ros_home : "/tmp") + "/test_repeat_seed";
  const std::string report = dir + ".txt";
  const std::string command = "rosrun quad_bringup repeat_seed --scenario moving_target_turns --seed 5 --run1-arg nodelets:=false "
      "--run2-arg nodelets:=true --dir " + dir + " > " + report + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string text = readFile(report);
  EXPECT_EQ(status, 0) << text;
  EXPECT_NE(text.find("the two flights are identical"), std::string::npos) << text;
  EXPECT_NE(text.find("run 1: grasp 1/1 [pick]: SUCCESS"), std::string::npos) << text;
  EXPECT_EQ(text.find(" 0 re-plans"), std::string::npos) << "the flight re-planned: " << text;
}

}  // namespace
