// The campaign tool on two seeds of the default scenario (the README shows one of 20 seeds over six
// scenarios): both runs fly through the whole pipeline in lockstep and hold the target, the CSV has one
// row per grasp with its figures, and the histogram is written. The same campaign --in-process (the
// cores in one process, no master) flies the same flights: the same outcome and figures, grasp by grasp.
// A pick-and-place sequence whose pick meets the turning target is re-planned in flight and then placed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

using Rows = std::vector<std::vector<std::string>>;

// Runs the campaign with `options` into `dir`; its CSV rows (without the header), checked for what every
// campaign of two default seeds must show.
Rows campaign(const std::string& dir, const std::string& options) {
  const std::string report = dir + ".txt";
  const std::string command =
      "rosrun quad_bringup campaign --scenario default --seeds 2 --out " + dir + " " + options + " > " + report + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string text = readFile(report);
  EXPECT_EQ(status, 0) << text;
  EXPECT_NE(text.find("2 of 2 runs succeeded"), std::string::npos) << text;
  std::istringstream csv(readFile(dir + "/campaign.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  EXPECT_EQ(lines.size(), 3u) << "a header and one row per grasp\n" << text;
  if (lines.empty()) return {};
  EXPECT_EQ(lines[0].rfind("scenario,seed,grasp,place,success,max_closure_error", 0), 0u) << lines[0];
  Rows rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> cells;
    std::istringstream row(lines[i]);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    EXPECT_GE(cells.size(), 11u) << lines[i];
    if (cells.size() < 11) continue;
    EXPECT_EQ(cells[4], "True") << lines[i];
    const double closure = std::stod(cells[5]);
    EXPECT_GT(closure, 0.0) << "a measured closure error, not a sentinel: " << lines[i];
    EXPECT_LT(closure, 0.015) << lines[i];
    rows.push_back(cells);
  }
  std::ifstream png(dir + "/campaign.png", std::ios::binary);
  EXPECT_TRUE(png.good()) << "no histogram\n" << text;
  return rows;
}

std::string campaignDir(const char* name) {
  const char* ros_home = std::getenv("ROS_HOME");
  return std::string(ros_home ? ros_home : "/tmp") + "/" + name;
}

TEST(Campaign, TwoSeedsOfTheDefaultScenarioThroughThePipelineAndInProcessFlyTheSameFlights) {
  const Rows ros = campaign(campaignDir("test_campaign"), "");
  const Rows in_process = campaign(campaignDir("test_campaign_in_process"), "--in-process");
  ASSERT_EQ(ros.size(), 2u);
  ASSERT_EQ(in_process.size(), ros.size());
  for (size_t i = 0; i < ros.size(); ++i) {
    SCOPED_TRACE("seed " + ros[i][1]);
    EXPECT_EQ(in_process[i][1], ros[i][1]);
    EXPECT_EQ(in_process[i][4], ros[i][4]) << "success";
    EXPECT_EQ(in_process[i][10], ros[i][10]) << "re-plans spliced";
    // The same flight: closure, tracking and hover errors, time at a limit and maneuver time agree (the
    // ROS mission measures the ground truth it received, so allow 0.1 mm and 1 ms).
    EXPECT_NEAR(std::stod(in_process[i][5]), std::stod(ros[i][5]), 1e-4) << "max closure error [m]";
    EXPECT_NEAR(std::stod(in_process[i][6]), std::stod(ros[i][6]), 1e-4) << "RMS tracking error [m]";
    EXPECT_NEAR(std::stod(in_process[i][7]), std::stod(ros[i][7]), 1e-4) << "final hover error [m]";
    EXPECT_NEAR(std::stod(in_process[i][8]), std::stod(ros[i][8]), 1e-3) << "time at a rotor limit [s]";
    EXPECT_NEAR(std::stod(in_process[i][9]), std::stod(ros[i][9]), 1e-3) << "maneuver time [s]";
  }
}

// The sequence of issue #14 ("pick-and-place sequences re-plan each leg the same way"), in process: the
// pick of the turning target is re-planned in flight and holds it, the place (a fixed point) releases it.
TEST(Campaign, APickAndPlaceOfTheTurningTargetIsReplannedInFlightThenPlaced) {
  const std::string dir = campaignDir("test_campaign_pick_and_place");
  const std::string report = dir + ".txt";
  const std::string command = "rosrun quad_bringup campaign --scenario moving_target_pick_and_place --seeds 1 --in-process --out " +
                              dir + " > " + report + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << readFile(report);
  std::istringstream csv(readFile(dir + "/campaign.csv"));
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(csv, line);) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  ASSERT_EQ(rows.size(), 3u) << "a header, the pick and the place\n" << readFile(report);
  ASSERT_GE(rows[1].size(), 11u);
  ASSERT_GE(rows[2].size(), 11u);
  EXPECT_EQ(rows[1][3], "False") << "grasp 1 is the pick";
  EXPECT_EQ(rows[1][4], "True") << "the pick holds the target";
  EXPECT_GE(std::stoi(rows[1][10]), 1) << "the pick is re-planned in flight";
  EXPECT_GT(std::stod(rows[1][5]), 0.0);
  EXPECT_LT(std::stod(rows[1][5]), 0.015) << "pick closure error [m]";
  EXPECT_EQ(rows[2][3], "True") << "grasp 2 is the place";
  EXPECT_EQ(rows[2][4], "True") << "the place releases it";
  EXPECT_LT(std::stod(rows[2][5]), 0.040) << "place error [m]";
}

}  // namespace
