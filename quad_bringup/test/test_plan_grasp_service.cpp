// rostest client of /plan_grasp: a valid request returns a physical trajectory; every invalid one is
// answered with success=false and a message naming the problem, and the server keeps serving.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <limits>
#include <quad_grasp_msgs/PlanGrasp.h>

namespace {

quad_grasp_msgs::PlanGrasp thesisRequest() {
  quad_grasp_msgs::PlanGrasp srv;
  auto& r = srv.request;
  r.initial.position.y = 4.0;
  r.initial.position.z = 3.0;
  r.initial.yaw = -0.75 * M_PI;
  r.final.position.y = -4.0;
  r.final.position.z = 3.0;
  r.final.yaw = -0.75 * M_PI;
  r.target_position.z = 0.478;
  r.target_velocity.y = 1.0;
  r.closure_class = quad_grasp_msgs::PlanGrasp::Request::CLASS_AUTO;
  r.mode = quad_grasp_msgs::PlanGrasp::Request::MODE_GLOBAL;
  return srv;
}

double distance(const geometry_msgs::Point& a, const geometry_msgs::Point& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

class PlanGraspService : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ros::service::waitForService("/plan_grasp", ros::Duration(60.0)))
        << "/plan_grasp did not appear within 60 s";
  }
  bool call(quad_grasp_msgs::PlanGrasp& srv) { return ros::service::call("/plan_grasp", srv); }
};

TEST_F(PlanGraspService, ValidRequestGivesAPhysicalTrajectory) {
  quad_grasp_msgs::PlanGrasp srv = thesisRequest();
  ASSERT_TRUE(call(srv));
  const auto& res = srv.response;
  ASSERT_TRUE(res.success) << res.message;
  const auto& traj = res.trajectory;
  ASSERT_GT(traj.points.size(), 100u);
  EXPECT_EQ(traj.header.frame_id, "world");
  EXPECT_NEAR(traj.sample_period, 0.01, 1e-12);
  EXPECT_NEAR(traj.points.back().time_from_start.toSec(), traj.duration, 1e-6);
  EXPECT_GE(traj.grasp_duration, 0.1 - 1e-12);  // T_g >= T_g,min of table 7.1
  int grasp_points = 0;
  for (const auto& p : traj.points) {
    for (double f : p.rotor_forces) {
      EXPECT_GE(f, -1e-6);
      EXPECT_LE(f, 10.0 + 1e-6);
    }
    const double t = p.time_from_start.toSec();
    if (p.phase == quad_grasp_msgs::TrajectoryPoint::PHASE_GRASP) {
      ++grasp_points;
      EXPECT_GE(t, traj.grasp_time - 1e-9);
      EXPECT_LE(t, traj.grasp_time + traj.grasp_duration + 1e-9);
      EXPECT_LT(distance(p.gripper_position, p.target_position), 1e-6) << "t = " << t;
    }
  }
  EXPECT_GE(grasp_points, 9);
  // Endpoints: the requested states.
  EXPECT_LT(distance(traj.points.front().position, srv.request.initial.position), 1e-9);
  EXPECT_LT(distance(traj.points.back().position, srv.request.final.position), 1e-9);
  // The closure starts on the meeting point.
  EXPECT_TRUE(res.closure.closure_class == "horizontal" || res.closure.closure_class == "vertical");
  EXPECT_GT(res.planning_time, 0.0);
}

// With extra control points the response carries the departure's shape; a re-plan that passes it back
// (depart_shape_guess) shapes its departure from it.
TEST_F(PlanGraspService, TheDepartureShapeComesBackAndWarmStartsAReplan) {
  quad_grasp_msgs::PlanGrasp srv = thesisRequest();
  srv.request.extra_control_points = -1;  // the thesis' transfers
  ASSERT_TRUE(call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_TRUE(srv.response.depart_shape.empty()) << "the thesis' transfers have no free shape";
  srv.request.extra_control_points = 4;  // and the server's ~transfer_extra_yaw_points
  ASSERT_TRUE(call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  const std::vector<double> shape = srv.response.depart_shape;
  ASSERT_GE(shape.size(), 12u);
  EXPECT_EQ(shape[0], 3.0);
  EXPECT_EQ(shape[10], 4.0);
  EXPECT_EQ(shape.size(), 12u + 3u * 4u + static_cast<size_t>(shape[11]))
      << "3, T_f, start and end (x y z yaw), k = 4, j, 4 points, j yaws";
  const double T_f = srv.response.trajectory.duration - srv.response.trajectory.grasp_time -
                     srv.response.trajectory.grasp_duration;
  EXPECT_NEAR(shape[1], T_f, 1e-9);
  quad_grasp_msgs::PlanGrasp replan = srv;
  replan.request.mode = quad_grasp_msgs::PlanGrasp::Request::MODE_FIXED;
  replan.request.guess = srv.response.closure;
  replan.request.depart_duration_guess = T_f;
  replan.request.depart_shape_guess = shape;
  ASSERT_TRUE(call(replan));
  ASSERT_TRUE(replan.response.success) << replan.response.message;
  EXPECT_NE(replan.response.message.find("departure shaped from the guess"), std::string::npos)
      << replan.response.message;
  EXPECT_EQ(replan.response.depart_shape.size(), shape.size());
  replan.request.depart_shape_guess.pop_back();
  ASSERT_TRUE(call(replan));
  EXPECT_FALSE(replan.response.success);
  EXPECT_NE(replan.response.message.find("depart_shape_guess: it is not a depart_shape"), std::string::npos)
      << replan.response.message;
}

TEST_F(PlanGraspService, InvalidRequestsAreRefusedWithAReason) {
  const auto expectRefused = [&](quad_grasp_msgs::PlanGrasp srv, const std::string& needle) {
    ASSERT_TRUE(call(srv)) << "the service dropped the call for: " << needle;
    EXPECT_FALSE(srv.response.success) << needle;
    EXPECT_NE(srv.response.message.find(needle), std::string::npos)
        << "expected '" << needle << "' in: " << srv.response.message;
    EXPECT_TRUE(srv.response.trajectory.points.empty());
  };
  quad_grasp_msgs::PlanGrasp srv = thesisRequest();
  srv.request.initial.position.x = std::numeric_limits<double>::quiet_NaN();
  expectRefused(srv, "initial.position is not finite");
  srv = thesisRequest();
  srv.request.mode = "fastest";
  expectRefused(srv, "unknown mode 'fastest'");
  srv = thesisRequest();
  srv.request.closure_class = "spiral";
  expectRefused(srv, "unknown closure_class 'spiral'");
  srv = thesisRequest();
  srv.request.sample_period = 30.0;
  expectRefused(srv, "sample_period");
  srv = thesisRequest();
  srv.request.final.position.x = 4000.0;
  expectRefused(srv, "final.position has magnitude");
  srv = thesisRequest();
  srv.request.mode = "fixed";
  srv.request.guess.closure_class = "horizontal";
  srv.request.guess.xi = 2.5;
  srv.request.guess.duration = 0.1;
  expectRefused(srv, "admissible interval");
  srv = thesisRequest();
  srv.request.mode = "local";
  srv.request.guess.closure_class = "helical";
  srv.request.guess.duration = 0.1;
  expectRefused(srv, "unknown guess.closure_class 'helical'");
  srv = thesisRequest();
  srv.request.depart_payload_mass = std::numeric_limits<double>::infinity();
  expectRefused(srv, "depart_payload_mass = inf kg must be finite");
  srv = thesisRequest();
  srv.request.approach_payload_mass = 5.0;  // (0.75 + 5) g > 4 F_max
  expectRefused(srv, "cannot hover");
  srv = thesisRequest();
  srv.request.max_tilt = std::numeric_limits<double>::quiet_NaN();
  expectRefused(srv, "max_tilt = nan rad must be at most pi");
  // Still serving afterwards.
  srv = thesisRequest();
  srv.request.mode = "fixed";
  srv.request.guess.closure_class = "horizontal";
  srv.request.guess.zeta = M_PI_2;
  srv.request.guess.xi = M_PI / 4;
  srv.request.guess.duration = 0.1;
  ASSERT_TRUE(call(srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.closure.xi, M_PI / 4);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_plan_grasp_service");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
