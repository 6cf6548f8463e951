// fly_in_process: flies a launch's scenario through the whole pipeline in one process, without a master
// (InProcessPipeline, in_process.h), from the parameters that launch would set:
//
//   roslaunch --dump-params quad_bringup grasp_demo.launch lockstep:=true seed:=3 scenario:=S > params.yaml
//   rosrun quad_bringup fly_in_process params.yaml
//
// Prints the mission's one-line summary of each grasp, one `result {...}` JSON line per grasp with the
// fields of quad_grasp_msgs/MissionResult, and a last line with the sim time, wall time and real-time
// factor. Exits 0 when every grasp succeeded, 1 when one failed, 2 for unusable parameters.
#include <chrono>
#include <cstdio>
#include <string>

#include "quad_bringup/in_process.h"

namespace {

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void printResult(const quad_bringup::GraspOutcome& o) {
  std::printf(
      "result {\"grasp\": %zu, \"grasps\": %zu, \"place\": %s, \"success\": %s, \"holding\": %s, "
      "\"max_closure_error\": %.17g, \"rms_tracking_error\": %.17g, \"final_hover_error\": %.17g, "
      "\"saturated_time\": %.17g, \"total_time\": %.17g, \"planning_time\": %.17g, \"replans\": %d, "
      "\"replans_dropped\": %d, \"replans_failed\": %d, \"replan_rate\": %.17g, \"replan_time_median\": %.17g, "
      "\"replan_time_max\": %.17g, \"meeting_shift\": %.17g, \"message\": %s}\n",
      o.grasp, o.grasps, o.place ? "true" : "false", o.success ? "true" : "false", o.holding ? "true" : "false",
      o.max_closure_error, o.rms_tracking_error, o.final_hover_error, o.saturated_time, o.total_time, o.planning_time,
      o.replans, o.replans_dropped, o.replans_failed, o.replan_rate, o.replan_time_median, o.replan_time_max,
      o.meeting_shift, jsonString(o.message).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: fly_in_process PARAMS.yaml   (the output of roslaunch --dump-params <launch> [args])\n");
    return 2;
  }
  std::string why;
  const std::optional<quad_grasp_planner::ParamSource> params = quad_grasp_planner::loadParamDump(argv[1], &why);
  quad_bringup::InProcessConfig config;
  if (!params || !quad_bringup::loadInProcessConfig(*params, &config, &why)) {
    std::fprintf(stderr, "fly_in_process: %s\n", why.c_str());
    return 2;
  }
  const auto wall_start = std::chrono::steady_clock::now();
  quad_bringup::InProcessPipeline pipeline(config);
  const std::vector<quad_bringup::GraspOutcome> outcomes = pipeline.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  bool all = !outcomes.empty();
  for (const quad_bringup::GraspOutcome& o : outcomes) {
    std::printf("%s\n", o.message.c_str());
    printResult(o);
    all = all && o.success;
  }
  for (const std::string& w : pipeline.warnings()) std::fprintf(stderr, "[warn] %s\n", w.c_str());
  const quad_bringup::InProcessCounts& n = pipeline.counts();
  std::printf("fly_in_process: %.3f s of sim time in %.3f s wall (real-time factor %.1f; %.0f without the planner's "
              "%.3f s), %ld physics steps, %ld rotor commands, link %ld sent / %ld dropped, %ld failsafe entries; %s\n",
              n.sim_time, wall, n.sim_time / std::max(wall, 1e-9), n.sim_time / std::max(wall - n.planning_wall, 1e-9),
              n.planning_wall, n.physics_steps, n.rotor_commands, n.link_sent, n.link_dropped, n.failsafe_entries,
              all ? "all grasps succeeded" : "FAILED");
  return all ? 0 : 1;
}
