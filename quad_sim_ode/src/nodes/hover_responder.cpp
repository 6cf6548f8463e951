// hover_responder: answers every IMU sample with four equal rotor forces m g / 4 stamped like the
// sample (a trivial "onboard" loop for the simulator's rostest and benchmark).
#include <quad_grasp_msgs/RotorCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "hover_responder");
  ros::NodeHandle nh;
  double mass = 0.0, gravity = 0.0;
  if (!nh.getParam("vehicle/mass", mass) || !nh.getParam("vehicle/gravity", gravity)) {
    ROS_FATAL("hover_responder: needs vehicle/mass and vehicle/gravity");
    return 1;
  }
  ros::Publisher pub = nh.advertise<quad_grasp_msgs::RotorCommand>("rotor_cmd", 10);
  quad_grasp_msgs::RotorCommand cmd;
  for (double& f : cmd.forces) f = mass * gravity / 4.0;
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
