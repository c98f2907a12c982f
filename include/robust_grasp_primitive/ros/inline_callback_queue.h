// InlineCallbackQueue: a roscpp callback queue that runs a subscription's message callback in
// the thread that received the message, when it can do so without breaking "one callback at a
// time, in arrival order" (docs/action_server.md, "Where the callbacks run").
//
// With ros::CallbackQueue, every message crosses two threads: roscpp's network thread reads and
// queues it, and the spinner thread wakes to run the callback. In lockstep the simulator waits
// for each of these hand-offs, and on a small machine a thread wake-up costs more than the
// callback itself. This queue skips the second wake-up when nothing else is running or waiting.
//
// Guarantees (the same as one thread spinning a ros::CallbackQueue):
// - callbacks of this queue never run concurrently: one mutex is held while any of them runs;
// - they run in the order they were added;
// - timers, service calls and anything added while another callback runs or waits go to the
//   deferred list, which the thread in spin()/callAvailable() runs;
// - removeByID (a Subscriber or Timer going) waits for a callback running in another thread.
//
// A message callback can therefore run in roscpp's network thread, or in the thread publishing
// it (intra-process), with roscpp's locks of that delivery held (the subscription's; inside one
// process also TopicManager's): it must not subscribe to or publish on its own topic, nor block
// on the spinner thread. Inline running never waits for run_mutex_ (try_lock: a busy queue
// defers), so a lock taken by our callbacks and held while they publish (actionlib's, say) cannot
// deadlock against the delivery's, provided every use of it runs inside this queue's callbacks,
// as the action server's does. (ThreadSanitizer reports that pair as a lock-order inversion: it
// does not see that the try_lock rules the overlap out.) Inline running starts with
// enableInline(), so that a latched message delivered while the owner is still being
// constructed, or actionlib's start-up publishing, happens before any callback runs inline.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>

#include <ros/callback_queue_interface.h>
#include <ros/node_handle.h>
#include <ros/time.h>

namespace robust_grasp_primitive {
namespace ros_io {

class InlineCallbackQueue : public ros::CallbackQueueInterface {
 public:
  InlineCallbackQueue() = default;
  InlineCallbackQueue(const InlineCallbackQueue&) = delete;
  InlineCallbackQueue& operator=(const InlineCallbackQueue&) = delete;
  ~InlineCallbackQueue() override;

  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t owner_id = 0) override;
  void removeByID(uint64_t owner_id) override;

  /// From now on, message callbacks may run in the thread that delivers them.
  void enableInline() { inline_enabled_.store(true); }

  /// Runs the deferred callbacks queued now, waiting up to `timeout` for the first one.
  void callAvailable(ros::WallDuration timeout);
  /// A node's start: reads ~inline_callbacks (default true) from `private_nh`, enables inline
  /// running if set, logs it as `who`; returns the setting.
  bool startInline(const ros::NodeHandle& private_nh, const char* who);
  /// A node's main loop: spin(), stop(), then one line of the counters on stdout (rosconsole
  /// prints nothing more after ros::shutdown).
  void spinThenReport(const char* who);

  /// callAvailable until ros::ok() is false or stop() is called.
  void spin();
  /// Makes spin() return; later callbacks are dropped.
  void stop();
  bool stopped() const { return stopped_.load(); }

  /// How many callbacks ran inline / deferred (for the bench and the tests).
  int64_t inlineCalls() const { return inline_calls_.load(); }
  int64_t deferredCalls() const { return deferred_calls_.load(); }

 private:
  struct Item {
    ros::CallbackInterfacePtr callback;
    uint64_t owner_id;
  };

  /// Runs one callback with run_mutex_ held by the caller, marking this thread as runner_ for
  /// the time; true if it must be tried again.
  bool runLocked(const ros::CallbackInterfacePtr& callback);

  std::mutex run_mutex_;                  // held while any callback of this queue runs
  std::atomic<std::thread::id> runner_{};  // the thread holding run_mutex_, if any
  std::mutex items_mutex_;
  std::condition_variable items_cv_;
  std::deque<Item> items_;  // deferred, in arrival order
  std::atomic<bool> inline_enabled_{false};
  std::atomic<bool> stopped_{false};
  std::atomic<int64_t> inline_calls_{0}, deferred_calls_{0};
};

}  // namespace ros_io
}  // namespace robust_grasp_primitive
