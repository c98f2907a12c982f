// grasp_stack_node: lcm_bridge and grasp_primitive_node in one process (docs/action_server.md,
// "One process"). The bridge's sensor topics and /clock reach the server, and the server's
// commands reach the bridge, as shared pointers inside the process (roscpp's intra-process
// delivery): no serialization and no TCP on the lockstep round trip. Anything outside the
// process (rosbag, rostopic, RViz) subscribes as usual and gets the same topics.
//
// Same topics, service, action, frames and parameters as the two executables; the parameters
// live under this node's private namespace: ~lcm_bridge/... and ~grasp_primitive_node/...
// (launch/demo.launch one_process:=true loads them there).
//
// Threads: the server's callbacks run one at a time on the main thread (its guarantee, as in
// grasp_primitive_node); the bridge's command and service callbacks on a spinner thread of their
// own; the bridge's LCM receive thread as in lcm_bridge.
//
// Exit codes: 0 clean shutdown, 1 bad parameters (the message names the parameter) or LCM
// could not be opened.
#include <exception>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include "robust_grasp_primitive/ros/grasp_primitive_server.h"
#include "robust_grasp_primitive/ros/lcm_bridge.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "grasp_stack_node");
  // Held for the whole of main: roscpp shuts the node down when its last NodeHandle goes.
  ros::NodeHandle nh;
  const ros::NodeHandle bridge_private("~lcm_bridge");
  const ros::NodeHandle server_private("~grasp_primitive_node");
  namespace rio = robust_grasp_primitive::ros_io;
  try {
    const rio::LcmBridgeOptions bridge_options = rio::LoadLcmBridgeOptions(bridge_private);
    const std::string why = bridge_options.validate();
    if (!why.empty()) {
      ROS_FATAL("grasp_stack_node: ~lcm_bridge/: %s", why.c_str());
      return 1;
    }
    const rio::GraspServerConfig server_config =
        rio::LoadGraspServerConfig(server_private);
    ROS_INFO_STREAM("grasp_stack_node: bridge options in force:\n"
                    << bridge_options.describe() << "\nserver parameters in force:\n"
                    << rio::DescribeGraspServerConfig(server_config));

    ros::CallbackQueue bridge_queue;
    ros::NodeHandle bridge_nh(nh);
    bridge_nh.setCallbackQueue(&bridge_queue);
    rio::LcmBridge bridge(bridge_nh, bridge_options);
    ros::AsyncSpinner bridge_spinner(1, &bridge_queue);
    bridge_spinner.start();

    // nh uses the global queue, spun below on this thread only.
    rio::GraspPrimitiveServer server(nh, server_config);
    ros::spin();
    bridge_spinner.stop();
    bridge.stop();
  } catch (const std::exception& e) {
    ROS_FATAL("grasp_stack_node: %s", e.what());
    return 1;
  }
  return 0;
}
