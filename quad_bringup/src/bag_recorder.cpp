#include "quad_bringup/bag_recorder.h"

#include <chrono>

namespace quad_bringup {

BagRecorder::BagRecorder(const std::string& path, const std::string& node) : node_(node) {
  if (!path.empty()) {
    bag_.open(path, rosbag::bagmode::Write);
    open_ = true;
    writer_ = std::thread([this] { writeQueued(); });
  }
}

void BagRecorder::writeQueued() {
  std::vector<std::function<void()>> batch;
  for (bool last = false; !last;) {
    bag_only_.callAvailable();  // their callbacks queue them: no thread wakes up for each
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // A batch per period, not a wake-up per message (the callbacks do not notify).
      closed_.wait_for(lock, std::chrono::milliseconds(5), [this] { return closing_; });
      last = closing_;
      batch.swap(queued_);
    }
    for (const auto& w : batch) w();
    batch.clear();
  }
}

void BagRecorder::close() {
  bag_only_.callAvailable();  // what arrived for the bag alone: shutting the subscriptions down drops it
  for (ros::Subscriber& s : subscribers_) s.shutdown();  // waits for callbacks in flight: not under the lock
  subscribers_.clear();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  closed_.notify_one();
  if (writer_.joinable()) writer_.join();  // it writes what was queued before it ends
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
