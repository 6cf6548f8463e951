// hover_responder: answers every IMU sample with four equal rotor forces m g / 4 stamped like the
// sample (a trivial "onboard" loop for the simulator's rostest and benchmark).
#include <quad_grasp_msgs/RotorCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>

#include <string>

#include "quad_grasp_planner/model_ros_conversions.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "hover_responder");
  ros::NodeHandle nh;
  quad_grasp_planner::VehicleParams vehicle;
  std::string why;
  if (!quad_grasp_planner::loadVehicleParams(nh, &vehicle, &why)) {
    ROS_FATAL("hover_responder: %s", why.c_str());
    return 1;
  }
  ros::Publisher pub = nh.advertise<quad_grasp_msgs::RotorCommand>("rotor_cmd", 10);
  quad_grasp_msgs::RotorCommand cmd;
  for (double& f : cmd.forces) f = vehicle.mass * vehicle.gravity / 4.0;
  ros::Subscriber sub = nh.subscribe<sensor_msgs::Imu>(
      "imu", 10,
      [&](const sensor_msgs::Imu::ConstPtr& imu) {
        cmd.header.stamp = imu->header.stamp;
        pub.publish(cmd);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::spin();
  return 0;
}
