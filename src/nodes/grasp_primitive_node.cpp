// grasp_primitive_node: the grasp-primitive action server (DESIGN.md "Interfaces",
// docs/action_server.md). main() only: parameters, construction, spin on one thread.
//
// Exit codes: 0 clean shutdown, 1 bad parameters (the message names the parameter).
#include <cstdio>
#include <exception>

#include <ros/ros.h>

#include "robust_grasp_primitive/ros/grasp_primitive_server.h"
#include "robust_grasp_primitive/ros/inline_callback_queue.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "grasp_primitive_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  namespace rio = robust_grasp_primitive::ros_io;
  try {
    const rio::GraspServerConfig config = rio::LoadGraspServerConfig(private_nh);
    ROS_INFO_STREAM("grasp_primitive_node: parameters in force:\n"
                    << rio::DescribeGraspServerConfig(config));
    // One callback at a time, in order: sensor, action and timer callbacks never run
    // concurrently. With ~inline_callbacks (default) a message callback runs in the thread that
    // received it when nothing else runs or waits (inline_callback_queue.h); the rest here.
    bool inline_callbacks = true;
    private_nh.param("inline_callbacks", inline_callbacks, inline_callbacks);
    rio::InlineCallbackQueue queue;
    nh.setCallbackQueue(&queue);
    rio::GraspPrimitiveServer server(nh, config);
    if (inline_callbacks) queue.enableInline();
    ROS_INFO("grasp_primitive_node: inline_callbacks: %s", inline_callbacks ? "true" : "false");
    queue.spin();
    queue.stop();
    // After ros::shutdown, rosconsole prints nothing more: stdout.
    std::printf("%s: callbacks run inline %lld, deferred %lld\n", "grasp_primitive_node",
             static_cast<long long>(queue.inlineCalls()),
             static_cast<long long>(queue.deferredCalls()));
  } catch (const std::exception& e) {
    ROS_FATAL("grasp_primitive_node: %s", e.what());
    return 1;
  }
  return 0;
}
