// UdpmReceiveSocket: grasp_sim's own receive side on udpm:// (no LCM receive thread).
// Needs UDP multicast on loopback, as the rostests do; port 7723 is this test's own.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "robust_grasp_primitive/lcm/udpm_receive_socket.h"

using robust_grasp_primitive::lcm_io::UdpmReceiveSocket;

namespace {

constexpr const char* kUrl = "udpm://239.255.76.67:7723?ttl=0";

/// Sends `bytes` as one datagram to kUrl's group and port, bypassing LCM.
void sendRaw(const std::string& bytes) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  const unsigned char ttl = 0, loop = 1;
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(7723);
  inet_pton(AF_INET, "239.255.76.67", &to.sin_addr);
  EXPECT_EQ(sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to),
                   sizeof to),
            static_cast<ssize_t>(bytes.size()));
  close(fd);
}

/// Handles until `want` handler calls came or 2 s passed.
int handleUntil(UdpmReceiveSocket& s, int want) {
  int calls = 0;
  for (int i = 0; i < 200 && calls < want; ++i) {
    const int r = s.handle(10, 1000);
    if (r > 0) calls += r;
  }
  return calls;
}

/// A publishing-only LCM instance and a socket that passed its self test, on kUrl.
class UdpmReceiveSocketTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(lcm.good());
    ASSERT_TRUE(socket.selfTest(lcm, 500)) << "no multicast on loopback?";
  }
  /// Counts the datagrams on `channel`.
  void count(const char* channel) {
    socket.subscribe(channel, [this](const lcm::ReceiveBuffer*, const std::string&) { ++calls; });
  }
  lcm::LCM lcm{kUrl};  // publishes only: never subscribes
  UdpmReceiveSocket socket{kUrl};
  int calls = 0;
};

}  // namespace

TEST_F(UdpmReceiveSocketTest, DeliversLcmMessagesOnItsChannelsOnlyInOrder) {
  std::vector<std::string> got;
  socket.subscribe("HAND_COMMAND", [&](const lcm::ReceiveBuffer* rb, const std::string& ch) {
    got.push_back(ch + ":" + std::string(static_cast<const char*>(rb->data), rb->data_size));
  });
  lcm.publish("HAND_COMMAND", "one", 3);
  lcm.publish("HAND_COMMANDS", "not mine", 8);  // exact names, not prefixes
  lcm.publish("WRIST_FT", "sensor", 6);
  lcm.publish("HAND_COMMAND", "", 0);
  lcm.publish("HAND_COMMAND", "three", 5);
  EXPECT_EQ(handleUntil(socket, 3), 3);
  EXPECT_EQ(got, (std::vector<std::string>{"HAND_COMMAND:one", "HAND_COMMAND:",
                                           "HAND_COMMAND:three"}));
  EXPECT_EQ(socket.malformed(), 0);
  // Nothing more is waiting: a wait times out with no call.
  EXPECT_EQ(socket.handle(20, 1000), 0);
}

TEST_F(UdpmReceiveSocketTest, UnreadableDatagramsAreCountedAndDropped) {
  count("SIM_COMMAND");
  const std::string lc02("LC02\0\0\0\1", 8), lc03("LC03\0\0\0\1", 8);
  sendRaw("junk");                             // too short
  sendRaw(std::string("XXXX\0\0\0\1SIM_COMMAND\0x", 21));  // bad magic
  sendRaw(lc02 + "SIM_COMMAND");              // no channel terminator
  sendRaw(lc03 + std::string(20, '\0'));      // a fragment of a large message
  sendRaw(lc02 + std::string("SIM_COMMAND\0ok", 14));  // a good one after them
  EXPECT_EQ(handleUntil(socket, 1), 1);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(socket.malformed(), 4);
}

TEST_F(UdpmReceiveSocketTest, OneHandleReadsAtMostItsBoundOfDatagramsWhateverTheirChannel) {
  count("SIM_COMMAND");
  for (int i = 0; i < 5; ++i) lcm.publish("WRIST_FT", "sensor", 6);  // the sim's own streams
  lcm.publish("SIM_COMMAND", "go", 2);
  // Wait until all six are queued, then: 3 read (none handled), 3 more (the last handled).
  for (int i = 0; i < 100; ++i) usleep(1000);
  EXPECT_EQ(socket.handle(0, 3), 0);
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(socket.handle(0, 3), 1);
  EXPECT_EQ(calls, 1);
}

TEST(UdpmReceiveSocket, BadUrlsSayWhatIsWrong) {
  EXPECT_FALSE(UdpmReceiveSocket::handles("memq://"));
  EXPECT_TRUE(UdpmReceiveSocket::handles(kUrl));
  for (const char* url : {"udpm://239.255.76.67:notaport", "udpm://not.an.address:7723",
                          "udpm://239.255.76.67:70000", "memq://"}) {
    try {
      UdpmReceiveSocket s(url);
      ADD_FAILURE() << url << " accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_FALSE(std::string(e.what()).empty()) << url;
    }
  }
}
