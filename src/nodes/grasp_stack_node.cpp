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
// Threads: the server's and the bridge's ROS callbacks run one at a time on the main thread
// (the server's guarantee, as in grasp_primitive_node); the bridge's LCM receive thread as in
// lcm_bridge.
//
// Exit codes: 0 clean shutdown, 1 bad parameters (the message names the parameter) or LCM
// could not be opened.
#include <exception>
#include <string>

#include <ros/ros.h>

#include "robust_grasp_primitive/ros/grasp_primitive_server.h"
#include "robust_grasp_primitive/ros/lcm_bridge.h"

namespace {

/// The messages name parameters as "~name"; here they live in "~ns/name".
std::string inNamespace(const std::string& ns, std::string message) {
  for (size_t at = message.find('~'); at != std::string::npos; at = message.find('~', at + 1))
    message.replace(at, 1, "~" + ns + "/");
  return message;
}

}  // namespace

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
      ROS_FATAL("grasp_stack_node: %s", inNamespace("lcm_bridge", why).c_str());
      return 1;
    }
    rio::GraspServerConfig server_config;
    try {
      server_config = rio::LoadGraspServerConfig(server_private);
    } catch (const std::exception& e) {
      ROS_FATAL("grasp_stack_node: %s", inNamespace("grasp_primitive_node", e.what()).c_str());
      return 1;
    }
    ROS_INFO_STREAM("grasp_stack_node: bridge options in force:\n"
                    << bridge_options.describe() << "\nserver parameters in force:\n"
                    << rio::DescribeGraspServerConfig(server_config));

    // One callback thread for both (this one, in ros::spin): a command the server publishes is
    // queued for the bridge's subscriber and runs right after the server's callback, without
    // waking another thread. The server keeps its guarantee (its callbacks never run
    // concurrently); the bridge's ROS callbacks only publish on LCM and never wait.
    rio::LcmBridge bridge(nh, bridge_options);
    rio::GraspPrimitiveServer server(nh, server_config);
    ros::spin();
    bridge.stop();
  } catch (const std::exception& e) {
    ROS_FATAL("grasp_stack_node: %s", e.what());
    return 1;
  }
  return 0;
}
