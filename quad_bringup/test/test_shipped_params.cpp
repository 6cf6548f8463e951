// rostest: every shipped YAML file read through the parameter struct of the node that loads it, on a
// real master, as the launch files load them: each loader accepts it, no key is unknown to it, and
// the values in the structs are the files' (read independently with yaml-cpp).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "quad_bringup/ros_conversions.h"
#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_grasp_planner/scenario_io.h"
#include "quad_se3_controller/ros_conversions.h"
#include "quad_sim_ode/ros_conversions.h"

namespace {

std::string bringupDir() {
  std::string dir;
  ros::NodeHandle("~").getParam("bringup_dir", dir);
  return dir;
}

YAML::Node file(const std::string& relative) { return YAML::LoadFile(bringupDir() + "/" + relative); }

TEST(ShippedParams, TheVehicleIsLoadedOnceAndFoundFromEveryNode) {
  EXPECT_EQ(quad_grasp_planner::vehicleNamespace(ros::NodeHandle("/quad/sim")), "/vehicle");
  EXPECT_EQ(quad_grasp_planner::vehicleNamespace(ros::NodeHandle("/quad")), "/vehicle");
  EXPECT_EQ(quad_grasp_planner::vehicleNamespace(ros::NodeHandle("/")), "/vehicle");
  quad_grasp_planner::VehicleParams from_master, from_file;
  std::string why;
  ASSERT_TRUE(quad_grasp_planner::loadVehicleParams(ros::NodeHandle("/quad/base_station"), &from_master, &why)) << why;
  ASSERT_TRUE(quad_grasp_planner::loadVehicleYaml(bringupDir() + "/config/vehicle.yaml", &from_file, &why)) << why;
  EXPECT_DOUBLE_EQ(from_master.mass, from_file.mass);
  EXPECT_TRUE(from_master.inertia.isApprox(from_file.inertia, 1e-15));
  EXPECT_DOUBLE_EQ(from_master.max_rotor_force, from_file.max_rotor_force);
  EXPECT_DOUBLE_EQ(from_master.gripper_zenith, from_file.gripper_zenith);
}

TEST(ShippedParams, TheSimulatorReadsEveryKeyOfSimYaml) {
  const ros::NodeHandle nh("/quad"), pnh("/quad/sim");
  EXPECT_TRUE(quad_sim_ode::warnUnknownSimKeys(pnh).empty());
  quad_sim_ode::SimWorldParams world;
  quad_sim_ode::SimRunnerParams runner;
  std::string why;
  ASSERT_TRUE(quad_sim_ode::loadSimWorldParams(nh, pnh, &world, &why)) << why;
  ASSERT_TRUE(quad_sim_ode::loadSimRunnerParams(nh, pnh, &runner, &why)) << why;
  const YAML::Node y = file("config/sim.yaml");
  EXPECT_DOUBLE_EQ(runner.physics_rate, y["physics_rate"].as<double>());
  EXPECT_DOUBLE_EQ(runner.lockstep_timeout, y["lockstep_timeout"].as<double>());
  EXPECT_DOUBLE_EQ(runner.odom_rate, y["odom_rate"].as<double>());
  EXPECT_DOUBLE_EQ(runner.gripper_state_rate, y["gripper_state_rate"].as<double>());
  EXPECT_DOUBLE_EQ(world.vehicle.motor_time_constant, y["motor_time_constant"].as<double>());
  EXPECT_DOUBLE_EQ(world.vehicle.linear_drag, y["linear_drag"].as<double>());
  EXPECT_DOUBLE_EQ(world.vehicle.ground_height, y["ground_height"].as<double>());
  EXPECT_DOUBLE_EQ(world.mocap.rate, y["mocap"]["rate"].as<double>());
  EXPECT_DOUBLE_EQ(world.mocap.latency, y["mocap"]["latency"].as<double>());
  EXPECT_DOUBLE_EQ(world.mocap.attitude_noise, y["mocap"]["attitude_noise"].as<double>());
  EXPECT_DOUBLE_EQ(world.imu.rate, y["imu"]["rate"].as<double>());
  EXPECT_DOUBLE_EQ(world.imu.accel_noise, y["imu"]["accel_noise"].as<double>());
  EXPECT_DOUBLE_EQ(world.imu.gyro_bias_walk, y["imu"]["gyro_bias_walk"].as<double>());
  EXPECT_DOUBLE_EQ(world.gripper.closing_time, y["gripper"]["closing_time"].as<double>());
  EXPECT_DOUBLE_EQ(world.gripper.target_mass, y["gripper"]["target_mass"].as<double>());
  EXPECT_DOUBLE_EQ(world.gripper.velocity_tolerance, y["gripper"]["velocity_tolerance"].as<double>());
  // The vehicle part is vehicle.yaml's, not a second copy.
  const YAML::Node v = file("config/vehicle.yaml")["vehicle"];
  EXPECT_DOUBLE_EQ(world.vehicle.mass, v["mass"].as<double>());
  EXPECT_DOUBLE_EQ(world.vehicle.max_rotor_force, v["max_rotor_force"].as<double>());
  EXPECT_NEAR(world.vehicle.gripper_offset.norm(), v["gripper_radius"].as<double>(), 1e-12);
}

TEST(ShippedParams, EveryControllerNodeReadsEveryKeyOfControllerYaml) {
  const YAML::Node y = file("config/controller.yaml");
  for (const char* ns : {"/quad/base_station", "/quad/onboard_attitude", "/quad/target_tracker"}) {
    SCOPED_TRACE(ns);
    const ros::NodeHandle pnh(ns);
    EXPECT_TRUE(quad_se3_controller::warnUnknownControllerKeys(pnh, "test").empty());
    quad_se3_controller::ControllerGains gains;
    quad_se3_controller::BaseStationParams station;
    quad_se3_controller::OnboardParams onboard;
    std::string why;
    ASSERT_TRUE(quad_se3_controller::loadGains(pnh, &gains, &why)) << why;
    ASSERT_TRUE(quad_se3_controller::loadBaseStationParams(pnh, &station, &why)) << why;
    ASSERT_TRUE(quad_se3_controller::loadOnboardParams(pnh, &onboard, &why)) << why;
    quad_se3_controller::TargetEstimatorParams target;
    ASSERT_TRUE(quad_se3_controller::loadTargetEstimatorParams(pnh, &target, &why)) << why;
    EXPECT_DOUBLE_EQ(target.acceleration_noise, y["target_estimator"]["acceleration_noise"].as<double>());
    EXPECT_DOUBLE_EQ(target.timeout, y["target_estimator"]["timeout"].as<double>());
    EXPECT_DOUBLE_EQ(target.max_innovation, y["target_estimator"]["max_innovation"].as<double>());
    const std::vector<double> kp = y["kp"].as<std::vector<double>>(), kw = y["kw"].as<std::vector<double>>();
    EXPECT_DOUBLE_EQ(gains.kp.z(), kp[2]);
    EXPECT_DOUBLE_EQ(gains.kw.x(), kw[0]);
    EXPECT_DOUBLE_EQ(gains.max_tilt, y["max_tilt"].as<double>());
    EXPECT_DOUBLE_EQ(gains.max_yaw_error, y["max_yaw_error"].as<double>());
    EXPECT_DOUBLE_EQ(station.rate, y["rate"].as<double>());
    EXPECT_DOUBLE_EQ(station.closure_gain_scale, y["closure_gain_scale"].as<double>());
    EXPECT_DOUBLE_EQ(station.payload_mass, y["believed_payload_mass"].as<double>());
    EXPECT_DOUBLE_EQ(station.snap_smoothing, y["snap_smoothing"].as<double>());
    EXPECT_DOUBLE_EQ(onboard.command_timeout, y["command_timeout"].as<double>());
    EXPECT_DOUBLE_EQ(onboard.failsafe_descent_rate, y["failsafe_descent_rate"].as<double>());
    EXPECT_DOUBLE_EQ(onboard.motor_time_constant, y["believed_motor_time_constant"].as<double>());
  }
}

TEST(ShippedParams, TheMissionTakesTheBaseStationsPayloadBelief) {
  quad_bringup::MissionNodeParams mission;
  std::string why;
  ASSERT_TRUE(quad_bringup::loadMissionNodeParams(ros::NodeHandle(), ros::NodeHandle("/mission"), &mission, &why))
      << why;
  EXPECT_DOUBLE_EQ(mission.mission.payload_mass, file("config/controller.yaml")["believed_payload_mass"].as<double>());
  std::vector<quad_grasp_planner::ScenarioGrasp> grasps;
  EXPECT_TRUE(quad_grasp_planner::loadScenarioYaml(mission.scenario_file, &grasps, &why)) << why;
}

TEST(ShippedParams, AMisspelledKeyIsReportedAndAWronglyTypedOneNamed) {
  ros::NodeHandle bad("/test_bad_sim");
  bad.setParam("mocap/rat", 100.0);
  bad.setParam("imu/rate", std::string("fast"));
  EXPECT_EQ(quad_sim_ode::warnUnknownSimKeys(bad), std::vector<std::string>{"mocap/rat"});
  quad_sim_ode::SimWorldParams world;
  std::string why;
  EXPECT_FALSE(quad_sim_ode::loadSimWorldParams(ros::NodeHandle("/quad"), bad, &world, &why));
  EXPECT_NE(why.find("/test_bad_sim/imu/rate"), std::string::npos) << why;

  ros::NodeHandle mission("/test_bad_mission");
  quad_bringup::MissionNodeParams params;
  EXPECT_FALSE(quad_bringup::loadMissionNodeParams(ros::NodeHandle(), mission, &params, &why));
  EXPECT_NE(why.find("scenario_file"), std::string::npos) << why;
  mission.setParam("scenario_file", std::string("x.yaml"));
  mission.setParam("settle_tme", 1.0);
  EXPECT_EQ(quad_grasp_planner::warnUnknownKeys(mission, {"scenario_file", "settle_time"}, "test"),
            std::vector<std::string>{"settle_tme"});
}

// The in-process pipeline (in_process.h) reads a launch's parameters from `roslaunch --dump-params`: every
// parameter this launch sets reads back from the dump with the master's value and type.
TEST(ShippedParams, ADumpOfTheLaunchHoldsWhatTheMasterHolds) {
  const char* ros_home = std::getenv("ROS_HOME");
  const std::string path = std::string(ros_home ? ros_home : "/tmp") + "/shipped_params_dump.yaml";
  const std::string command = "roslaunch --dump-params quad_bringup shipped_params.test > " + path;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::string why;
  const std::optional<quad_grasp_planner::ParamSource> dump = quad_grasp_planner::loadParamDump(path, &why);
  ASSERT_TRUE(dump) << why;
  const quad_grasp_planner::ParamSource master{ros::NodeHandle()};
  size_t compared = 0;
  for (const std::string& name : dump->names()) {
    if (name.rfind("/test_", 0) == 0 || name.rfind("/shipped_params/", 0) == 0) continue;  // other tests' keys
    XmlRpc::XmlRpcValue from_dump, from_master;
    ASSERT_TRUE(dump->getParam(name, from_dump)) << name;
    ASSERT_TRUE(master.getParam(name, from_master)) << name << " is in the dump, not on the master";
    EXPECT_EQ(from_dump.toXml(), from_master.toXml()) << name;
    ++compared;
  }
  EXPECT_GT(compared, 100u) << "the shipped files set over a hundred parameters";
  quad_se3_controller::ControllerGains from_dump, from_master;
  ASSERT_TRUE(quad_se3_controller::loadGains(dump->at("/quad/base_station"), &from_dump, &why)) << why;
  ASSERT_TRUE(quad_se3_controller::loadGains(ros::NodeHandle("/quad/base_station"), &from_master, &why)) << why;
  EXPECT_EQ(from_dump.kp, from_master.kp);
  EXPECT_EQ(from_dump.kw, from_master.kw);
}

TEST(ShippedParams, NoVehicleAnywhereIsAClearError) {
  ros::NodeHandle nh("/test_no_vehicle");
  XmlRpc::XmlRpcValue vehicle;
  ASSERT_TRUE(ros::param::get("/vehicle", vehicle));
  ros::param::del("/vehicle");
  quad_grasp_planner::VehicleParams v;
  std::string why;
  EXPECT_FALSE(quad_grasp_planner::loadVehicleParams(nh, &v, &why));
  EXPECT_NE(why.find("vehicle.yaml"), std::string::npos) << why;
  ros::param::set("/vehicle", vehicle);
  EXPECT_TRUE(quad_grasp_planner::loadVehicleParams(nh, &v, &why)) << why;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_shipped_params");
  return RUN_ALL_TESTS();
}
