// The mission's bag recorder writes on a thread of its own, in batches: every message queued before
// close() is in the bag, in the order each writer queued it, under the latched header of the recording
// node; a write after close() is dropped, and close() is idempotent. No master is needed for the
// latched writes (subscriptions are covered by the pipeline rostests, which read the mission's bags).
#include <gtest/gtest.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "quad_bringup/bag_recorder.h"

namespace {

TEST(BagRecorder, WritesEveryQueuedMessageInOrderUnderTheLatchedHeader) {
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                           "/test_bag_recorder_" + std::to_string(::getpid()) + ".bag";
  constexpr unsigned kPerTopic = 3000;
  {
    quad_bringup::BagRecorder recorder(path, "/mission");
    std::vector<std::thread> writers;
    for (const std::string topic : {"/a", "/b"}) {
      writers.emplace_back([&recorder, topic] {
        for (unsigned i = 0; i < kPerTopic; ++i) {
          rosgraph_msgs::Clock m;
          m.clock = ros::Time(i);
          recorder.writeLatched(topic, ros::Time(1.0 + 1e-3 * i), m);
        }
      });
    }
    for (std::thread& w : writers) w.join();
    recorder.close();  // the writer thread may still hold most of the queue here
    rosgraph_msgs::Clock late;
    recorder.writeLatched("/a", ros::Time(100.0), late);  // dropped, no crash
    recorder.close();
  }
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  for (const std::string topic : {"/a", "/b"}) {
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    ASSERT_EQ(view.size(), kPerTopic) << topic;
    unsigned expected = 0;
    for (const rosbag::MessageInstance& m : view) {
      const rosgraph_msgs::Clock::ConstPtr msg = m.instantiate<rosgraph_msgs::Clock>();
      ASSERT_TRUE(msg != nullptr);
      EXPECT_EQ(msg->clock, ros::Time(expected)) << topic;
      EXPECT_EQ(m.getTime(), ros::Time(1.0 + 1e-3 * expected)) << topic;
      ASSERT_TRUE(m.getConnectionHeader() != nullptr);
      EXPECT_EQ(m.getConnectionHeader()->at("latching"), "1");
      EXPECT_EQ(m.getCallerId(), "/mission");
      ++expected;
    }
  }
  bag.close();
  std::remove(path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::Time::init();
  return RUN_ALL_TESTS();
}
