#include "quad_bringup/bag_recorder.h"

namespace quad_bringup {

BagRecorder::BagRecorder(const std::string& path, const std::string& node) : node_(node) {
  if (!path.empty()) {
    bag_.open(path, rosbag::bagmode::Write);
    open_ = true;
  }
}

void BagRecorder::close() {
  for (ros::Subscriber& s : subscribers_) s.shutdown();  // waits for callbacks in flight: not under the lock
  subscribers_.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  if (open_) {
    try {
      bag_.close();
    } catch (const rosbag::BagException& e) {
      ROS_ERROR("mission: closing the bag failed: %s", e.what());
    }
  }
  open_ = false;
}

}  // namespace quad_bringup
