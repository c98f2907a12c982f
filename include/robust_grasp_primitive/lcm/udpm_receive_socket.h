// UdpmReceiveSocket: the receive side of a udpm:// URL, without LCM's receive thread. grasp_sim
// reads its commands with it, and lcm_bridge the sim's streams.
//
// Why: an lcm::LCM instance that subscribes to anything on udpm runs a receive thread that
// sleeps in select() on a socket joined to the multicast group, and hands each datagram to the
// thread calling handle() through a pipe: two thread wake-ups per message. In grasp_sim every
// datagram the sim itself publishes (1350 per simulated second) lands on that socket too and
// wakes that thread; on the development VM a wake-up costs more than the send (lcm_publish
// measured 4.3 us per message with no subscription and 7-11 us with one, docs/sim_parameters.md,
// "What LCM costs"). This socket is joined to the same group and port, and whoever owns it reads
// it in its own thread: the sim without blocking when it looks for commands (with poll() only in
// lockstep and paced waits), the bridge when its fd() is readable. Several datagrams per
// recvmmsg().
//
// Only LCM's small-message datagram ("LC02": magic, sequence number, channel, NUL, payload) is
// parsed: every message of this package is far below LCM's fragmentation size (64 kB). A
// fragmented ("LC03") or otherwise unreadable datagram is counted and dropped; datagrams on
// channels without a handler (one's own traffic, other peers') are skipped. Handlers get an
// lcm::ReceiveBuffer as from LCM, in arrival order, in the calling thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <sys/socket.h>

#include <lcm/lcm-cpp.hpp>

namespace robust_grasp_primitive {
namespace lcm_io {

class UdpmReceiveSocket {
 public:
  using Handler = std::function<void(const lcm::ReceiveBuffer* rbuf, const std::string& channel)>;

  /// Parses `url` (udpm://GROUP:PORT[?options]), binds to PORT and joins GROUP. Throws
  /// std::runtime_error with the reason when any of that fails.
  explicit UdpmReceiveSocket(const std::string& url);
  ~UdpmReceiveSocket();
  UdpmReceiveSocket(const UdpmReceiveSocket&) = delete;
  UdpmReceiveSocket& operator=(const UdpmReceiveSocket&) = delete;

  /// True for the URLs this class reads (udpm://..., or empty = LCM's default udpm URL).
  static bool handles(const std::string& url);

  /// Calls `handler` for every datagram on exactly `channel`.
  void subscribe(const std::string& channel, Handler handler);

  /// Waits up to `timeout_ms` (0: not at all) for datagrams, then dispatches what is queued,
  /// reading at most `max_datagrams` (those on other channels included, so that a flood cannot
  /// hold the caller). Returns the number of handler calls, or -1 when the wait was
  /// interrupted or the socket failed.
  int handle(int timeout_ms, int max_datagrams);

  /// The channel of selfTest's probe, as LCM's own self test.
  static constexpr const char* kSelfTestChannel = "LCM_SELF_TEST";

  /// The socket for `url`, self-tested through `lcm` (selfTest, 500 ms). Throws
  /// std::runtime_error with the reason (the socket's, or "multicast did not loop back: self
  /// test failed"); callers add what to do about it.
  static std::unique_ptr<UdpmReceiveSocket> openSelfTested(const std::string& url, lcm::LCM& lcm);

  /// Sends one empty LCM message on kSelfTestChannel through `lcm` and waits up to
  /// `timeout_ms` for it to come back on this socket: false when multicast does not loop back
  /// here (no route, a firewall), which would leave the sim deaf to every command.
  bool selfTest(lcm::LCM& lcm, int timeout_ms);

  /// The non-blocking socket, for a caller's own poll()/epoll (then handle(0, ...)).
  int fd() const { return fd_; }

  /// Datagrams dropped as unreadable (not LC02, truncated, no channel terminator, fragments).
  int64_t malformed() const { return malformed_; }

 private:
  /// Reads what is queued into the batch buffers, stamped with the time read; returns the
  /// datagram count (0: none).
  int readBatch();
  bool dispatch(const char* data, size_t size);

  int fd_ = -1;
  std::vector<std::pair<std::string, Handler>> handlers_;
  std::vector<std::vector<char>> buffers_;
  std::vector<iovec> iov_;     ///< one per buffer, set up once
  std::vector<mmsghdr> msgs_;  ///< recvmmsg's headers over iov_; it fills in the lengths
  size_t next_ = 0, count_ = 0;  ///< the batch: buffers_[next_ .. count_) not yet dispatched
  int64_t batch_utime_ = 0;      ///< when the batch was read (the handlers' recv_utime)
  int64_t malformed_ = 0;
  bool probing_ = false;
  bool probe_seen_ = false;
};

}  // namespace lcm_io
}  // namespace robust_grasp_primitive
