// quad_bringup's shipped files through the planner's io library: the vehicle file is table 7.1, every
// scenario loads, and every shipped scenario plans.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <fstream>

#include "quad_grasp_planner/scenario_io.h"

namespace quad_grasp_planner {
namespace {

const std::string kBringup = QUAD_BRINGUP_DIR;

TEST(ScenarioIo, ShippedVehicleFileIsTable71) {
  VehicleParams v;
  std::string why;
  ASSERT_TRUE(loadVehicleYaml(kBringup + "/config/vehicle.yaml", &v, &why)) << why;
  const VehicleParams table71;
  EXPECT_DOUBLE_EQ(v.mass, table71.mass);
  EXPECT_TRUE(v.inertia.isApprox(table71.inertia, 1e-12));
  EXPECT_DOUBLE_EQ(v.max_rotor_force, table71.max_rotor_force);
  EXPECT_NEAR(v.gripper_zenith, table71.gripper_zenith, 1e-12);
}

TEST(ScenarioIo, MissingVehicleParameterIsNamed) {
  const std::string path = ::testing::TempDir() + "/vehicle_missing.yaml";
  std::ofstream(path) << "vehicle: {mass: 0.75}\n";
  VehicleParams v;
  std::string why;
  EXPECT_FALSE(loadVehicleYaml(path, &v, &why));
  EXPECT_NE(why.find("vehicle.inertia"), std::string::npos) << why;
}

TEST(ScenarioIo, MalformedScenarioSaysWhere) {
  const std::string path = ::testing::TempDir() + "/bad_scenario.yaml";
  std::ofstream(path) << "initial: {position: [0, 4]}\nfinal: {position: [0, -4, 3]}\ntarget: {position: [0, 0, 0]}\n";
  std::vector<ScenarioGrasp> grasps;
  std::string why;
  EXPECT_FALSE(loadScenarioYaml(path, &grasps, &why));
  EXPECT_NE(why.find("initial.position"), std::string::npos) << why;
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, LoadsAndPlansEveryGrasp) {
  std::vector<ScenarioGrasp> grasps;
  std::string why;
  ASSERT_TRUE(loadScenarioYaml(kBringup + "/scenarios/" + GetParam() + ".yaml", &grasps, &why)) << why;
  ASSERT_FALSE(grasps.empty());
  const VehicleParams v;
  const GraspPlanner planner(v);
  FlatBoundary end;
  for (size_t i = 0; i < grasps.size(); ++i) {
    PlanRequest req = grasps[i].request;
    if (grasps[i].chained) req.initial = end;
    const PlanResult plan = planner.plan(req);
    ASSERT_TRUE(plan.success) << GetParam() << " grasp " << i << ": " << plan.message;
    EXPECT_LE(plan.max_violation, 1e-6);
    end = planEndState(plan);
    EXPECT_LT((end.position - req.final.position).norm(), 1e-9);
  }
  // CSV export has a header and one row per sample.
  const std::string csv = ::testing::TempDir() + "/" + GetParam() + ".csv";
  const PlanResult plan = planner.plan(grasps[0].request);
  ASSERT_TRUE(writeTrajectory(csv, plan, &why)) << why;
  std::ifstream in(csv);
  std::string line;
  size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, plan.samples.size() + 1);
}

// The section 6.6 example is a planner example: the thesis' space cannot plan it (test_planner_core plans it
// with extra control points). Its file holds the example as the thesis states it.
TEST(ScenarioIo, TheSection66ScenarioIsTheThesisExample) {
  std::vector<ScenarioGrasp> grasps;
  std::string why;
  ASSERT_TRUE(loadScenarioYaml(kBringup + "/scenarios/thesis_6_6_fixed.yaml", &grasps, &why)) << why;
  ASSERT_EQ(grasps.size(), 1u);
  const PlanRequest& req = grasps[0].request;
  EXPECT_EQ(req.mode, PlanMode::kFixed);
  EXPECT_LT((req.initial.position - Eigen::Vector3d(0, -10, 2)).norm(), 1e-12);
  EXPECT_LT(req.initial.velocity.norm() + req.initial.acceleration.norm() + req.initial.jerk.norm(), 1e-12);
  EXPECT_LT(req.target_position.norm() + req.target_velocity.norm(), 1e-12);
  EXPECT_EQ(req.guess.closure_class, ClosureClass::kHorizontal);
  EXPECT_DOUBLE_EQ(req.guess.zeta, 0.0);
  EXPECT_DOUBLE_EQ(req.guess.xi, 0.4);
  EXPECT_DOUBLE_EQ(req.guess.duration, 0.2);
  EXPECT_EQ(req.guess.direction, 1);
  const PlanResult thesis = GraspPlanner(VehicleParams()).plan(req);
  EXPECT_FALSE(thesis.success);
  EXPECT_NE(thesis.message.find("least violation"), std::string::npos) << thesis.message;
}

INSTANTIATE_TEST_SUITE_P(Bringup, ShippedScenario,
                         ::testing::Values("default", "thesis_7_1_fixed_target", "thesis_7_2_moving_target",
                                           "thesis_7_4_fixed_target", "thesis_7_4_moving_target",
                                           "pick_and_place"));

// The planner's CLI finds this package's scenarios and vehicle file by name through the environment
// hook of quad_bringup (QUAD_GRASP_SCENARIO_PATH, QUAD_GRASP_VEHICLE_FILE), without depending on it.
TEST(PlanGraspCli, FindsAShippedScenarioByNameThroughTheEnvironmentHook) {
  const char* path = std::getenv("QUAD_GRASP_SCENARIO_PATH");
  ASSERT_NE(path, nullptr) << "the workspace's environment lacks quad_bringup's hook";
  EXPECT_EQ(std::string(path), kBringup + "/scenarios");
  const std::string csv = ::testing::TempDir() + "/cli_thesis_7_1.csv";
  std::remove(csv.c_str());
  const std::string command = std::string(PLAN_GRASP_CLI) + " thesis_7_1_fixed_target --out " + csv + " > " +
                              ::testing::TempDir() + "/cli.log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in(csv);
  std::string line;
  size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_GT(rows, 100u) << "the CLI wrote the plan";
}

TEST(PlanGraspCli, AnUnknownNameIsAClearError) {
  const std::string log = ::testing::TempDir() + "/cli_unknown.log";
  const std::string command = std::string(PLAN_GRASP_CLI) + " no_such_scenario > " + log + " 2>&1";
  EXPECT_NE(std::system(command.c_str()), 0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("no scenario no_such_scenario.yaml in $QUAD_GRASP_SCENARIO_PATH"), std::string::npos) << text;
}

}  // namespace
}  // namespace quad_grasp_planner
