// ParamSource over a parameter dump (roslaunch --dump-params), without a master: names resolve as a
// NodeHandle's, values keep the master's types, and the suite's readers give the same answers and the
// same errors as they do on the master.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_grasp_planner/ros_conversions.h"

namespace {

namespace qgp = quad_grasp_planner;

std::string writeDump(const std::string& text) {
  char path[] = "/tmp/param_dump_XXXXXX";
  const int fd = mkstemp(path);
  if (fd >= 0) close(fd);
  std::ofstream(path) << text;
  return path;
}

// What `roslaunch --dump-params` prints: absolute leaf names, lists, nested maps inside lists.
const char* kDump = R"(/lockstep: true
/mission/replan_rate: 10.0
/mission/scenario_file: /tmp/x.yaml
/mission/replan_evaluations: 150
/mission/label: '42'
/quad/base_station/kp:
- 7.0
- 7
- 9.0
/quad/base_station/rate: 100
/quad/sim/lockstep_participants:
- /quad/base_station
- /mission
/quad/sim/target/position: [0, -3.5, 0.478]
/scenario/grasps:
- initial: {position: [0, 4, 3], yaw: 0.5}
/vehicle/mass: 0.75
/vehicle/arm_length: 0.2
/vehicle/drag_to_thrust: 0.0035
/vehicle/min_rotor_force: 0.0
/vehicle/max_rotor_force: 10.0
/vehicle/gripper_azimuth: 0.0
/vehicle/gripper_zenith: 3.14159
/vehicle/gripper_radius: 0.7
/vehicle/min_grasp_duration: 0.1
/vehicle/gravity: 9.81
/vehicle/inertia: [0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.02]
)";

class ParamDump : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = writeDump(kDump);
    std::string why;
    root_ = qgp::loadParamDump(path_, &why);
    ASSERT_TRUE(root_.has_value()) << why;
  }
  void TearDown() override { std::remove(path_.c_str()); }
  std::string path_;
  std::optional<qgp::ParamSource> root_;
};

TEST_F(ParamDump, NamesResolveAsANodeHandlesAndValuesKeepTheirTypes) {
  const qgp::ParamSource mission = root_->at("/mission"), station = root_->at("/quad").at("base_station");
  EXPECT_EQ(mission.getNamespace(), "/mission");
  EXPECT_EQ(station.getNamespace(), "/quad/base_station");
  EXPECT_EQ(mission.resolveName("replan_rate"), "/mission/replan_rate");
  EXPECT_EQ(mission.resolveName("/lockstep"), "/lockstep");
  bool lockstep = false;
  EXPECT_TRUE(mission.getParam("/lockstep", lockstep));
  EXPECT_TRUE(lockstep);
  double rate = 0.0;
  EXPECT_TRUE(mission.getParam("replan_rate", rate));
  EXPECT_DOUBLE_EQ(rate, 10.0);
  EXPECT_TRUE(station.getParam("rate", rate)) << "an integer reads as a double, as on the master";
  EXPECT_DOUBLE_EQ(rate, 100.0);
  std::string label;
  EXPECT_TRUE(mission.getParam("label", label)) << "a quoted number stays a string";
  EXPECT_EQ(label, "42");
  EXPECT_FALSE(mission.getParam("label", rate)) << "a string is not a number";
  EXPECT_FALSE(mission.getParam("replan_rate", label)) << "a number is not a string";
  std::vector<double> kp;
  EXPECT_TRUE(station.getParam("kp", kp));
  EXPECT_EQ(kp, (std::vector<double>{7.0, 7.0, 9.0}));
  std::vector<std::string> who;
  EXPECT_TRUE(root_->at("/quad/sim").getParam("lockstep_participants", who));
  EXPECT_EQ(who, (std::vector<std::string>{"/quad/base_station", "/mission"}));
  EXPECT_FALSE(mission.hasParam("missing"));
  EXPECT_TRUE(root_->hasParam("/quad/sim/target")) << "a namespace is a parameter (a map), as on the master";
  XmlRpc::XmlRpcValue grasps;
  ASSERT_TRUE(root_->getParam("/scenario/grasps", grasps));
  ASSERT_EQ(grasps.getType(), XmlRpc::XmlRpcValue::TypeArray);
  EXPECT_DOUBLE_EQ(static_cast<double>(grasps[0]["initial"]["yaw"]), 0.5);
  EXPECT_EQ(root_->names().size(), 21u);
}

TEST_F(ParamDump, TheSuitesReadersGiveTheMastersAnswersAndErrors) {
  const qgp::ParamSource mission = root_->at("/mission");
  double rate = 0.0;
  long evaluations = 0;
  std::string why;
  EXPECT_TRUE(qgp::readNumbers(mission, {{"replan_rate", &rate}, {"missing", &rate}}, &why)) << why;
  EXPECT_DOUBLE_EQ(rate, 10.0);
  EXPECT_TRUE(qgp::readIntegers(mission, {{"replan_evaluations", &evaluations, 0, 1000}}, &why)) << why;
  EXPECT_EQ(evaluations, 150);
  EXPECT_FALSE(qgp::readIntegers(mission, {{"replan_evaluations", &evaluations, 0, 100}}, &why));
  EXPECT_NE(why.find("/mission/replan_evaluations must be an integer in [0, 100]"), std::string::npos) << why;
  EXPECT_FALSE(qgp::readNumbers(mission, {{"label", &rate}}, &why));
  EXPECT_NE(why.find("/mission/label must be a number"), std::string::npos) << why;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  EXPECT_TRUE(qgp::readVector3(root_->at("/quad/sim"), "target/position", &p, &why)) << why;
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(0, -3.5, 0.478)));
  const std::vector<std::string> unknown = qgp::warnUnknownKeys(mission, {"replan_rate", "scenario_file", "replan_evaluations"}, "test");
  EXPECT_EQ(unknown, (std::vector<std::string>{"label"}));
  // The vehicle is found where the launch files load it once, from any node's namespace.
  EXPECT_EQ(qgp::vehicleNamespace(root_->at("/quad/base_station")), "/vehicle");
  qgp::VehicleParams vehicle;
  ASSERT_TRUE(qgp::loadVehicleParams(root_->at("/quad"), &vehicle, &why)) << why;
  EXPECT_DOUBLE_EQ(vehicle.mass, 0.75);
  EXPECT_DOUBLE_EQ(vehicle.inertia(2, 2), 0.02);
}

// plan_grasp_server's options from a launch's dump: the shaping's solver and continuation as given, and
// a value the planner cannot use refused with the parameter's name.
TEST(ParamDumpFile, ThePlannersShapeOptionsAreReadAndBadValuesRefused) {
  const qgp::VehicleParams vehicle;
  const auto load = [&](const std::string& lines, qgp::PlannerOptions* options, std::string* why) {
    const std::string path = writeDump(lines);
    const std::optional<qgp::ParamSource> root = qgp::loadParamDump(path, why);
    std::remove(path.c_str());
    return root.has_value() && qgp::loadPlannerOptions(root->at("/plan_grasp_server"), vehicle, options, why);
  };
  qgp::PlannerOptions options;
  std::string why;
  ASSERT_TRUE(load("/plan_grasp_server/transfer_extra_points: 10\n/plan_grasp_server/shape_solver: sqp\n"
                   "/plan_grasp_server/shape_continuation: 0.67\n",
                   &options, &why))
      << why;
  EXPECT_EQ(options.shape.extra_control_points, 10);
  EXPECT_EQ(options.shape.solver, qgp::ShapeSolver::kSqp);
  EXPECT_DOUBLE_EQ(options.shape.continuation, 0.67);
  qgp::PlannerOptions defaults;
  ASSERT_TRUE(load("/plan_grasp_server/time_budget: 1.0\n", &defaults, &why)) << why;
  EXPECT_EQ(defaults.shape.solver, qgp::ShapeSolver::kSlsqp) << "the node's default";
  ASSERT_TRUE(load("/plan_grasp_server/shape_solver: slsqp\n", &options, &why)) << why;
  EXPECT_EQ(options.shape.solver, qgp::ShapeSolver::kSlsqp);
  for (const char* bad : {"/plan_grasp_server/shape_solver: ipopt\n", "/plan_grasp_server/shape_solver: 1\n"}) {
    qgp::PlannerOptions refused;
    EXPECT_FALSE(load(bad, &refused, &why)) << bad;
    EXPECT_NE(why.find("/plan_grasp_server/shape_solver must be"), std::string::npos) << why;
  }
  qgp::PlannerOptions refused;
  EXPECT_FALSE(load("/plan_grasp_server/shape_continuation: 1.5\n", &refused, &why));
  EXPECT_NE(why.find("/plan_grasp_server/shape_continuation must be in (0, 1)"), std::string::npos) << why;
  // The global search's threads: 0 (one per core) by default, as given, and a count it cannot use refused.
  EXPECT_EQ(defaults.search_threads, 0);
  ASSERT_TRUE(load("/plan_grasp_server/search_threads: 1\n", &options, &why)) << why;
  EXPECT_EQ(options.search_threads, 1);
  for (const char* bad : {"/plan_grasp_server/search_threads: -1\n", "/plan_grasp_server/search_threads: 1.5\n"}) {
    qgp::PlannerOptions no;
    EXPECT_FALSE(load(bad, &no, &why)) << bad;
    EXPECT_NE(why.find("search_threads"), std::string::npos) << why;
  }
  // The frontier configuration's knobs (README, "Optimality"): the library's defaults unless given.
  EXPECT_EQ(defaults.shape.samples_per_span, 6);
  EXPECT_EQ(defaults.shape.coarsest_points, 1);
  EXPECT_DOUBLE_EQ(defaults.shape.stop_gain, 3e-5);
  EXPECT_FALSE(defaults.search_c3_transfers);
  ASSERT_TRUE(load("/plan_grasp_server/transfer_continuity: 4\n/plan_grasp_server/shape_samples_per_span: 3\n"
                   "/plan_grasp_server/shape_coarsest_points: 5\n/plan_grasp_server/search_c3_transfers: true\n"
                   "/plan_grasp_server/shape_stop_gain: 0.001\n",
                   &options, &why))
      << why;
  EXPECT_EQ(options.shape.samples_per_span, 3);
  EXPECT_EQ(options.shape.coarsest_points, 5);
  EXPECT_TRUE(options.search_c3_transfers);
  EXPECT_DOUBLE_EQ(options.shape.stop_gain, 1e-3);
  for (const char* bad : {"/plan_grasp_server/shape_samples_per_span: 1\n", "/plan_grasp_server/shape_coarsest_points: 0\n",
                          "/plan_grasp_server/search_c3_transfers: 3\n", "/plan_grasp_server/shape_stop_gain: -1\n"}) {
    qgp::PlannerOptions no;
    EXPECT_FALSE(load(bad, &no, &why)) << bad;
    EXPECT_NE(why.find(std::string(bad).substr(19, 12)), std::string::npos) << why;
  }
}

TEST(ParamDumpFile, AnUnusableFileIsAnErrorThatSaysWhy) {
  std::string why;
  EXPECT_FALSE(qgp::loadParamDump("/nonexistent/params.yaml", &why).has_value());
  EXPECT_NE(why.find("cannot read the parameter dump"), std::string::npos) << why;
  const std::string list = writeDump("- 1\n- 2\n");
  EXPECT_FALSE(qgp::loadParamDump(list, &why).has_value());
  EXPECT_NE(why.find("not a map"), std::string::npos) << why;
  std::remove(list.c_str());
  const std::string relative = writeDump("mission/rate: 1\n");
  EXPECT_FALSE(qgp::loadParamDump(relative, &why).has_value());
  EXPECT_NE(why.find("not an absolute parameter name"), std::string::npos) << why;
  std::remove(relative.c_str());
}

}  // namespace
