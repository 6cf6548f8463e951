// The campaign tool on two seeds of the default scenario (the README shows one of 20 seeds over six
// scenarios): both runs fly through the whole pipeline in lockstep and hold the target, the CSV has one
// row per grasp with its figures, and the histogram is written.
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

TEST(Campaign, TwoSeedsOfTheDefaultScenarioThroughThePipeline) {
  const char* ros_home = std::getenv("ROS_HOME");
  const std::string dir = std::string(ros_home ? ros_home : "/tmp") + "/test_campaign";
  const std::string report = dir + ".txt";
  const std::string command = "rosrun quad_bringup campaign --scenario default --seeds 2 --out " + dir + " > " + report + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string text = readFile(report);
  EXPECT_EQ(status, 0) << text;
  EXPECT_NE(text.find("2 of 2 runs succeeded"), std::string::npos) << text;
  std::istringstream csv(readFile(dir + "/campaign.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u) << "a header and one row per grasp\n" << text;
  EXPECT_EQ(lines[0].rfind("scenario,seed,grasp,place,success,max_closure_error", 0), 0u) << lines[0];
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> cells;
    std::istringstream row(lines[i]);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_GE(cells.size(), 9u) << lines[i];
    EXPECT_EQ(cells[4], "True") << lines[i];
    const double closure = std::stod(cells[5]);
    EXPECT_GT(closure, 0.0) << "a measured closure error, not a sentinel: " << lines[i];
    EXPECT_LT(closure, 0.015) << lines[i];
  }
  std::ifstream png(dir + "/campaign.png", std::ios::binary);
  EXPECT_TRUE(png.good()) << "no histogram\n" << text;
}

}  // namespace
