// The controller's nodes link the planner's vehicle model and flat map only: no planner and no NLopt on
// the vehicle (DESIGN.md section 1: the onboard loop must not carry the optimiser). Checked with ldd.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace {

std::string sharedLibraries(const std::string& binary) {
  std::string out;
  FILE* pipe = popen(("ldd " + binary + " 2>&1").c_str(), "r");
  if (!pipe) return out;
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe)) out += buffer;
  pclose(pipe);
  return out;
}

TEST(ControllerNodes, LinkNeitherThePlannerNorNlopt) {
  for (const std::string binary : {ONBOARD_BINARY, BASE_STATION_BINARY}) {
    const std::string libs = sharedLibraries(binary);
    ASSERT_NE(libs.find("libquad_grasp_planner_model.so"), std::string::npos) << binary << ":\n" << libs;
    EXPECT_EQ(libs.find("nlopt"), std::string::npos) << binary << " links NLopt:\n" << libs;
    EXPECT_EQ(libs.find("libquad_grasp_planner_core"), std::string::npos) << binary << " links the planner:\n" << libs;
    EXPECT_EQ(libs.find("not found"), std::string::npos) << libs;
  }
}

}  // namespace
