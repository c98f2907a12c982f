// InlineCallbackQueue (include/robust_grasp_primitive/ros/inline_callback_queue.h) with real
// roscpp subscriptions, publishers and timers in one process (rostest: needs a master).
//
// What it must keep from one thread spinning a ros::CallbackQueue: callbacks one at a time, in
// arrival order, none lost; a Subscriber going away waits for its running callback. What it
// adds: a message delivered while nothing runs or waits is handled in the delivering thread,
// before publish() returns (intra-process here; roscpp's network thread across processes).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <boost/make_shared.hpp>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/Int32.h>

#include "robust_grasp_primitive/ros/inline_callback_queue.h"

using robust_grasp_primitive::ros_io::InlineCallbackQueue;

namespace {

using std_msgs::Int32;

/// Publishes on `topic` (latched off) once its subscriber in this process is connected.
ros::Publisher connectedPublisher(ros::NodeHandle& nh, const std::string& topic) {
  ros::Publisher pub = nh.advertise<Int32>(topic, 10000);
  for (int i = 0; i < 500 && pub.getNumSubscribers() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GT(pub.getNumSubscribers(), 0u) << topic;
  return pub;
}

/// As a shared pointer: roscpp hands it to a subscriber in this process in the publishing
/// thread, before publish() returns (a message published by value is serialized and delivered
/// later, by roscpp's network thread).
Int32::ConstPtr value(int v) {
  auto m = boost::make_shared<Int32>();
  m->data = v;
  return m;
}

/// Waits up to 5 s for `done`.
template <class F>
bool waitFor(F done) {
  for (int i = 0; i < 500; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

/// A queue under test, a node handle whose callbacks go to it, and one for the publishers.
class InlineQueue : public ::testing::Test {
 protected:
  InlineQueue() { nh.setCallbackQueue(&queue); }
  /// Subscribes on `topic`; the callback records the value and the thread it ran in.
  ros::Subscriber recordOn(const std::string& topic) {
    return nh.subscribe<Int32>(topic, 10, [this](const Int32::ConstPtr& m) {
      ran_in = std::this_thread::get_id();
      got = m->data;
    });
  }
  InlineCallbackQueue queue;  // declared first: outlives the handles' subscriptions
  ros::NodeHandle nh;
  ros::NodeHandle pub_nh;
  std::atomic<int> got{-1};
  std::thread::id ran_in;
};

}  // namespace

TEST_F(InlineQueue, AnIdleQueueRunsTheMessageInTheDeliveringThreadBeforePublishReturns) {
  ros::Subscriber sub = recordOn("inline_test/idle");
  ros::Publisher pub = connectedPublisher(pub_nh, "inline_test/idle");
  queue.enableInline();
  pub.publish(value(7));
  EXPECT_EQ(got.load(), 7);  // already: nobody spins this queue
  EXPECT_EQ(ran_in, std::this_thread::get_id());
  EXPECT_EQ(queue.inlineCalls(), 1);
  EXPECT_EQ(queue.deferredCalls(), 0);
}

TEST_F(InlineQueue, WithoutEnableInlineEverythingWaitsForTheSpinningThread) {
  ros::Subscriber sub = recordOn("inline_test/off");
  ros::Publisher pub = connectedPublisher(pub_nh, "inline_test/off");
  pub.publish(value(3));
  EXPECT_EQ(got.load(), -1);
  std::thread spinner([&] { queue.callAvailable(ros::WallDuration(1.0)); });
  const std::thread::id spinner_id = spinner.get_id();
  spinner.join();
  EXPECT_EQ(got.load(), 3);
  EXPECT_EQ(ran_in, spinner_id);
  EXPECT_EQ(queue.inlineCalls(), 0);
  EXPECT_EQ(queue.deferredCalls(), 1);
}

TEST_F(InlineQueue, UnderLoadCallbacksNeverOverlapAndEachPublishersMessagesStayInOrder) {
  constexpr int kPublishers = 3;
  constexpr int kMessages = 2000;
  std::atomic<int> inside{0}, overlaps{0};
  std::vector<int> last(kPublishers, -1);
  std::vector<int> count(kPublishers, 0);
  int out_of_order = 0;
  std::mutex record;  // only for reading the results from this thread; callbacks never wait
  const auto enter = [&] {
    if (inside.fetch_add(1) != 0) overlaps.fetch_add(1);
  };
  std::vector<ros::Subscriber> subs;
  for (int p = 0; p < kPublishers; ++p) {
    subs.push_back(nh.subscribe<Int32>(
        "inline_test/load" + std::to_string(p), kMessages, [&, p](const Int32::ConstPtr& m) {
          enter();
          std::lock_guard<std::mutex> lock(record);
          if (m->data != last[p] + 1) ++out_of_order;
          last[p] = m->data;
          ++count[p];
          inside.fetch_sub(1);
        }));
  }
  // A timer on the same queue: always deferred, and it holds the queue a little each time.
  std::atomic<int> timer_calls{0};
  ros::SteadyTimer timer = nh.createSteadyTimer(ros::WallDuration(0.001), [&](const ros::SteadyTimerEvent&) {
    enter();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    timer_calls.fetch_add(1);
    inside.fetch_sub(1);
  });
  std::vector<ros::Publisher> pubs;
  for (int p = 0; p < kPublishers; ++p)
    pubs.push_back(connectedPublisher(pub_nh, "inline_test/load" + std::to_string(p)));
  queue.enableInline();
  std::thread spinner([&] {
    while (!queue.stopped() && ros::ok()) queue.callAvailable(ros::WallDuration(0.01));
  });
  std::vector<std::thread> publishers;
  for (int p = 0; p < kPublishers; ++p) {
    publishers.emplace_back([&, p] {
      for (int i = 0; i < kMessages; ++i) {
        pubs[p].publish(value(i));
        // Bursts of 20, then a pause in which the queue can go idle, so that messages are run
        // both inline and deferred (with bursts of 100 and 0.5 ms pauses, a loaded machine
        // once ran all 6,000 deferred).
        if (i % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
  }
  for (std::thread& t : publishers) t.join();
  const auto allReached = [&](int n) {
    return waitFor([&] {
      std::lock_guard<std::mutex> lock(record);
      for (int c : count)
        if (c < n) return false;
      return true;
    });
  };
  EXPECT_TRUE(allReached(kMessages));
  // How many ran inline under load depends on the scheduling (a loaded machine once ran all
  // 6,000 deferred), so it is only printed. Then, with the timer stopped and everything
  // delivered, the queue is idle: one more message per publisher, each waited for, runs inline,
  // in order after those deferred (the first may still meet the spinner releasing the queue).
  timer.stop();
  const auto inline_under_load = queue.inlineCalls();
  std::printf("under load: %lld inline, %lld deferred (timer: %d)\n",
              static_cast<long long>(inline_under_load),
              static_cast<long long>(queue.deferredCalls()), timer_calls.load());
  for (int p = 0; p < kPublishers; ++p) {
    pubs[p].publish(value(kMessages));
    EXPECT_TRUE(waitFor([&] {
      std::lock_guard<std::mutex> lock(record);
      return count[p] == kMessages + 1;
    })) << "publisher " << p;
  }
  queue.stop();
  spinner.join();
  std::lock_guard<std::mutex> lock(record);
  for (int p = 0; p < kPublishers; ++p) EXPECT_EQ(count[p], kMessages + 1) << "publisher " << p;
  EXPECT_EQ(out_of_order, 0);
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_GT(timer_calls.load(), 0);
  EXPECT_GT(queue.inlineCalls(), inline_under_load);
  EXPECT_GT(queue.deferredCalls(), 0);  // the timer's, and messages that came while it ran
}

TEST_F(InlineQueue, AMessagePublishedFromInsideACallbackWaitsForItAndRunsAfterIt) {
  std::vector<std::string> order;
  ros::Publisher second_pub = pub_nh.advertise<Int32>("inline_test/second", 10);
  ros::Subscriber first = nh.subscribe<Int32>("inline_test/first", 10, [&](const Int32::ConstPtr&) {
    order.push_back("first begins");
    second_pub.publish(value(2));  // same queue, same thread: must not run nested
    order.push_back("first ends");
  });
  ros::Subscriber second = nh.subscribe<Int32>("inline_test/second", 10, [&](const Int32::ConstPtr&) {
    order.push_back("second");
  });
  ros::Publisher first_pub = connectedPublisher(pub_nh, "inline_test/first");
  ASSERT_TRUE(waitFor([&] { return second_pub.getNumSubscribers() > 0; }));
  queue.enableInline();
  first_pub.publish(value(1));
  ASSERT_EQ(order.size(), 2u);
  queue.callAvailable(ros::WallDuration(1.0));
  ASSERT_EQ(order.size(), 3u);
  EXPECT_EQ(order[0], "first begins");
  EXPECT_EQ(order[1], "first ends");
  EXPECT_EQ(order[2], "second");
}

TEST_F(InlineQueue, ATimerStoppedElsewhereWaitsForItsRunningCallback) {
  queue.enableInline();
  std::atomic<bool> started{false}, finished{false};
  ros::SteadyTimer timer = nh.createSteadyTimer(
      ros::WallDuration(0.01),
      [&](const ros::SteadyTimerEvent&) {
        started = true;
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        finished = true;
      },
      /*oneshot=*/true);
  std::thread spinner([&] { queue.callAvailable(ros::WallDuration(2.0)); });
  ASSERT_TRUE(waitFor([&] { return started.load(); }));
  timer.stop();  // the owner may go next: its callback must be over
  EXPECT_TRUE(finished.load()) << "stop() returned while the callback was still running";
  spinner.join();
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "inline_callback_queue_test");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
