// sim_benchmark: core physics steps per second (vehicle alone, and the whole SimWorld with sensors),
// then the node's real-time factor in lockstep with a trivial hover responder in another process
// (roslaunch quad_bringup sim_benchmark.launch), and what bounds it.
//   rosrun quad_sim_ode sim_benchmark [--steps N] [--no-node] [--duration S]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "quad_sim_ode/sim_world.h"

namespace qs = quad_sim_ode;

namespace {

template <typename F>
double stepsPerSecond(long steps, F step) {
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < steps; ++i) step();
  return steps / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 2000000;
  bool node = true;
  double duration = 20.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) steps = std::atol(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-node")) node = false;
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc) duration = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: sim_benchmark [--steps N] [--no-node] [--duration S]\n");
      return 2;
    }
  }
  qs::QuadrotorSim quad(qs::SimParams{});
  quad.resetHover(Eigen::Vector3d(0, 0, 3), 0.0);
  const double hover = quad.params().mass * quad.params().gravity / 4;
  quad.setRotorCommand(Eigen::Vector4d::Constant(hover));
  const double core = stepsPerSecond(steps, [&] { quad.step(1e-3); });
  qs::SimWorld world(qs::SimWorldParams{});
  world.resetHover(Eigen::Vector3d(0, 0, 3), 0.0);
  world.setRotorCommand(Eigen::Vector4d::Constant(hover));
  const double full = stepsPerSecond(steps / 2, [&] { world.step(1e-3); });
  std::printf("quad_sim_ode benchmark (one thread)\n");
  std::printf("  core physics (RK4, 17 states):        %10.0f steps/s  = %6.0fx real time at 1 kHz\n", core,
              core / 1000);
  std::printf("  SimWorld (physics + mocap + IMU + gripper): %6.0f steps/s  = %6.0fx real time at 1 kHz\n", full,
              full / 1000);
  if (!node) return 0;
  // Twice, /clock at the physics rate (1 kHz) both times: with the trivial responder as a wall-time node
  // (it needs no clock: it answers with the IMU sample's stamp) and as a sim-time node, which receives
  // every /clock tick. The difference is what each sim-time node costs the lockstep exchange; rosout,
  // started by roslaunch, is one in both runs.
  struct Run {
    const char* label;
    const char* args;
  };
  for (const Run& run : {Run{"responder on wall time", "responder_sim_time:=false"},
                         Run{"responder on sim time (a /clock subscriber)", "responder_sim_time:=true"}}) {
    const std::string command = "roslaunch quad_bringup sim_benchmark.launch duration:=" + std::to_string(duration) +
                                " " + run.args + " 2>&1";
    std::printf("  node in lockstep with hover_responder in another process, %s, /clock at 1 kHz ...\n",
                run.label);
    std::fflush(stdout);
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr) {
      std::printf("  could not run roslaunch\n");
      return 1;
    }
    char line[1024];
    double rtf = -1.0, wall = -1.0, sim = -1.0;
    long misses = -1;
    while (std::fgets(line, sizeof(line), pipe) != nullptr) {
      const char* p = std::strstr(line, "quad_sim: stopped at t = ");
      if (p != nullptr) {
        std::sscanf(p, "quad_sim: stopped at t = %lf s after %lf s wall (real-time factor %lf), %ld", &sim, &wall,
                    &rtf, &misses);
      }
    }
    pclose(pipe);
    if (rtf < 0.0) {
      std::printf("  the node run did not report (is a roscore port free? see logs/ros)\n");
      return 1;
    }
    const double exchanges = sim * 500.0;  // one IMU sample -> rotor command exchange every 2 ms
    const double physics_wall = sim * 1000.0 / core;
    std::printf("  lockstep real-time factor:              %10.2f  (%.1f s simulated in %.2f s wall, %ld misses)\n",
                rtf, sim, wall, misses);
    std::printf("  bound: %.0f us of wall time per IMU -> rotor-command exchange (physics %.1f us of it): the\n"
                "  publish/answer round trip between two roscpp processes (two socket writes, four thread wake-ups)\n"
                "  and the /clock ticks every sim-time process has to receive set the factor\n",
                1e6 * (wall - physics_wall) / exchanges, 1e6 * physics_wall / exchanges);
  }
  return 0;
}
