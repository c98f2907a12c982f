// InlineCallbackQueue (include/robust_grasp_primitive/ros/inline_callback_queue.h).
#include "robust_grasp_primitive/ros/inline_callback_queue.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>

#include <ros/console.h>
#include <ros/init.h>
#include <ros/subscription_queue.h>

namespace robust_grasp_primitive {
namespace ros_io {

InlineCallbackQueue::~InlineCallbackQueue() {
  stop();
}

bool InlineCallbackQueue::runLocked(const ros::CallbackInterfacePtr& callback) {
  struct Runner {  // this thread holds run_mutex_ while the callback runs, however it ends
    std::atomic<std::thread::id>& id;
    ~Runner() { id.store(std::thread::id()); }
  } runner{runner_};
  runner_.store(std::this_thread::get_id());
  if (!callback->ready()) return true;
  return callback->call() == ros::CallbackInterface::TryAgain;
}

void InlineCallbackQueue::addCallback(const ros::CallbackInterfacePtr& callback,
                                      uint64_t owner_id) {
  if (stopped_.load()) return;
  const std::thread::id self = std::this_thread::get_id();
  // Only a message, only when enabled, never nested inside one of our own callbacks (this
  // thread holds run_mutex_ then), and never past a deferred one (order).
  if (inline_enabled_.load() && runner_.load() != self &&
      dynamic_cast<ros::SubscriptionQueue*>(callback.get()) != nullptr) {
    std::unique_lock<std::mutex> run(run_mutex_, std::try_to_lock);
    if (run.owns_lock()) {
      bool none_waiting;
      {
        std::lock_guard<std::mutex> items(items_mutex_);
        none_waiting = items_.empty();
      }
      if (none_waiting) {
        bool again = false;
        try {
          again = runLocked(callback);
        } catch (const std::exception& e) {
          // The delivering thread is roscpp's: an exception must not unwind through it.
          ROS_ERROR("callback threw (message dropped): %s", e.what());
        }
        if (!again) {
          inline_calls_.fetch_add(1);
          return;
        }
      }
    }
  }
  {
    std::lock_guard<std::mutex> items(items_mutex_);
    items_.push_back(Item{callback, owner_id});
  }
  items_cv_.notify_one();
}

void InlineCallbackQueue::removeByID(uint64_t owner_id) {
  const auto drop = [&] {
    std::lock_guard<std::mutex> items(items_mutex_);
    items_.erase(std::remove_if(items_.begin(), items_.end(),
                                [&](const Item& i) { return i.owner_id == owner_id; }),
                 items_.end());
  };
  if (runner_.load() == std::this_thread::get_id()) {
    drop();  // from inside one of our callbacks (a timer stopping itself, say)
    return;
  }
  // Wait for a callback running in another thread: its owner may be going away.
  std::lock_guard<std::mutex> run(run_mutex_);
  drop();
}

void InlineCallbackQueue::callAvailable(ros::WallDuration timeout) {
  size_t n = 0;
  {
    std::unique_lock<std::mutex> items(items_mutex_);
    if (items_.empty() && !stopped_.load()) {
      items_cv_.wait_for(items, std::chrono::nanoseconds(timeout.toNSec()),
                         [&] { return !items_.empty() || stopped_.load(); });
    }
    n = items_.size();
  }
  for (size_t i = 0; i < n && !stopped_.load(); ++i) {
    std::lock_guard<std::mutex> run(run_mutex_);
    Item item;
    {
      std::lock_guard<std::mutex> items(items_mutex_);
      if (items_.empty()) return;
      item = std::move(items_.front());
      items_.pop_front();
    }
    // An exception goes on to the spinning thread, as with ros::CallbackQueue.
    const bool again = runLocked(item.callback);
    if (again) {
      std::lock_guard<std::mutex> items(items_mutex_);
      items_.push_front(std::move(item));
      return;  // tried again on the next call, not in a busy loop here
    }
    deferred_calls_.fetch_add(1);
  }
}

bool InlineCallbackQueue::startInline(const ros::NodeHandle& private_nh, const char* who) {
  bool on = true;
  private_nh.param("inline_callbacks", on, on);
  if (on) enableInline();
  ROS_INFO("%s: inline_callbacks: %s", who, on ? "true" : "false");
  return on;
}

void InlineCallbackQueue::spinThenReport(const char* who) {
  spin();
  stop();
  std::printf("%s: callbacks run inline %lld, deferred %lld\n", who,
              static_cast<long long>(inlineCalls()), static_cast<long long>(deferredCalls()));
}

void InlineCallbackQueue::spin() {
  while (ros::ok() && !stopped_.load()) callAvailable(ros::WallDuration(0.1));
}

void InlineCallbackQueue::stop() {
  inline_enabled_.store(false);
  stopped_.store(true);
  std::unique_lock<std::mutex> run(run_mutex_, std::defer_lock);
  // A callback running in another thread ends first; from inside one, there is none other.
  if (runner_.load() != std::this_thread::get_id()) run.lock();
  {
    std::lock_guard<std::mutex> items(items_mutex_);
    items_.clear();
  }
  items_cv_.notify_all();
}

}  // namespace ros_io
}  // namespace robust_grasp_primitive
