// radio_link: relays AttitudeCommand from the base station (~input, default attitude_cmd) to the
// onboard loop (~output, default onboard/attitude_cmd) through the RadioLink model (latency, jitter,
// drops, rate limit), on sim time. In lockstep (README, "Lockstep") each packet is forwarded as soon as its
// arrival instant is drawn, with deliver_at set to it (the onboard loop holds it until then), and the
// link runs at the instants its channel frees, which the simulator holds for it. Parameters: ~latency [s], ~jitter [s], ~drop_probability,
// ~max_rate [Hz], ~seed, ~update_rate [Hz]; service ~set_enabled (std_srvs/SetBool).
#include <quad_grasp_msgs/AttitudeCommand.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>

#include <string>

#include "quad_grasp_planner/nodes/lockstep_client.h"
#include "quad_grasp_planner/nodes/node_context.h"
#include "quad_grasp_planner/nodes/publish_shared.h"
#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_sim_ode/ros_conversions.h"
#include "quad_sim_ode/sensors.h"

namespace quad_sim_ode {

int runRadioLink(quad_grasp_planner::NodeContext& ctx) {
  ros::NodeHandle &nh = ctx.nh, &pnh = ctx.pnh;
  quad_sim_ode::RadioLinkParams params;
  unsigned link_seed = 0;
  double update_rate = 1000.0;
  std::string why;
  if (!quad_sim_ode::loadRadioLinkParams(pnh, &params, &link_seed, &update_rate, &why)) {
    ROS_FATAL("radio_link: %s", why.c_str());
    return 1;
  }
  quad_sim_ode::RadioLink<quad_grasp_msgs::AttitudeCommand> link(params, link_seed);
  ros::Publisher out = nh.advertise<quad_grasp_msgs::AttitudeCommand>("onboard/attitude_cmd", 20);
  bool enabled = true;  // ~set_enabled false silences the link (tests the onboard failsafe)
  ros::ServiceServer enable_srv = pnh.advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
      "set_enabled", [&](std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
        enabled = req.data;
        res.success = true;
        res.message = enabled ? "link enabled" : "link silenced";
        ROS_WARN("radio_link: %s", res.message.c_str());
        return true;
      });
  quad_grasp_planner::LockstepClient lockstep(nh, ctx.name);
  // Lockstep: forward what the channel starts sending now, stamped with its arrival instant.
  const auto forward = [&](double now) {
    while (const auto sent = link.transmit(now)) {
      quad_grasp_msgs::AttitudeCommand m = sent->second;
      m.deliver_at = ros::Time(sent->first);
      const auto sequence = m.sequence;
      quad_grasp_planner::publishShared(out, std::move(m));
      lockstep.produced("quad/onboard/attitude_cmd", sequence);
    }
    const std::optional<double> next = link.nextTransmission();
    return next ? *next : 0.0;
  };
  ros::Subscriber in = nh.subscribe<quad_grasp_msgs::AttitudeCommand>(
      "attitude_cmd", 20,
      [&](const quad_grasp_msgs::AttitudeCommand::ConstPtr& msg) {
        if (!lockstep.enabled()) {
          if (enabled) link.send(ros::Time::now().toSec(), *msg);
          return;
        }
        // The base station's tick, not this node's view of /clock, times the packet.
        const double sent = msg->sent.isZero() ? lockstep.now() : msg->sent.toSec();
        if (enabled) link.send(sent, *msg);
        lockstep.setNext(forward(std::max(sent, lockstep.now())));
        lockstep.handled("quad/attitude_cmd", msg->sequence);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  std::vector<quad_grasp_msgs::AttitudeCommand> delivered;
  ros::Timer timer;
  if (lockstep.enabled()) {
    lockstep.consumes("quad/attitude_cmd", [&] { return in.getNumPublishers() > 0; });
    lockstep.produces("quad/onboard/attitude_cmd");
    lockstep.onClock(forward);
  } else {
    timer = nh.createTimer(ros::Duration(1.0 / update_rate), [&](const ros::TimerEvent&) {
      delivered.clear();
      link.update(ros::Time::now().toSec(), &delivered);
      for (const auto& m : delivered) quad_grasp_planner::publishShared(out, m);
    });
  }
  ros::Timer report = nh.createTimer(ros::Duration(10.0), [&](const ros::TimerEvent&) {
    ROS_INFO("radio_link: %ld sent, %ld delivered, %ld dropped (%ld overwritten), mean latency %.1f ms",
             link.sent(), link.delivered(), link.dropped(), link.overwritten(), 1e3 * link.meanLatency());
  });
  ROS_INFO("radio_link: latency %.1f ms + up to %.1f ms jitter, %.1f%% drops, %.0f Hz", 1e3 * params.latency,
           1e3 * params.jitter, 100 * params.drop_probability, params.max_rate);
  ctx.spin();
  return 0;
}

}  // namespace quad_sim_ode
