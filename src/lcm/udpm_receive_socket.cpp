#include "robust_grasp_primitive/lcm/udpm_receive_socket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace robust_grasp_primitive {
namespace lcm_io {
namespace {

constexpr uint32_t kShortMagic = 0x4c433032;  // "LC02": one datagram, one message
constexpr size_t kShortHeaderBytes = 8;          // magic, sequence number
constexpr size_t kMaxDatagramBytes = 65536;
constexpr size_t kBatch = 16;  ///< datagrams per recvmmsg()

uint32_t readBigEndian32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return ntohl(v);
}

int64_t nowUtime() {
  timeval tv{};
  gettimeofday(&tv, nullptr);
  return static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
}

}  // namespace

bool UdpmReceiveSocket::handles(const std::string& url) { return url.rfind("udpm://", 0) == 0; }

UdpmReceiveSocket::UdpmReceiveSocket(const std::string& url) {
  if (!handles(url)) throw std::runtime_error("not a udpm:// URL: '" + url + "'");
  // udpm://GROUP:PORT?opts; LCM's defaults for what is left out.
  std::string rest = url.substr(7);
  rest = rest.substr(0, rest.find('?'));
  std::string group = "239.255.76.67";
  int port = 7667;
  if (!rest.empty()) {
    const size_t colon = rest.find(':');
    group = rest.substr(0, colon);
    if (colon != std::string::npos) {
      const std::string p = rest.substr(colon + 1);
      char* end = nullptr;
      const long v = std::strtol(p.c_str(), &end, 10);
      if (p.empty() || *end != '\0' || v <= 0 || v > 65535)
        throw std::runtime_error("bad port in LCM URL '" + url + "'");
      port = static_cast<int>(v);
    }
  }
  in_addr group_addr{};
  if (inet_pton(AF_INET, group.c_str(), &group_addr) != 1)
    throw std::runtime_error("bad multicast group in LCM URL '" + url + "'");

  fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("socket(): ") + std::strerror(errno));
  auto fail = [&](const char* what) {
    const std::string why = std::string(what) + ": " + std::strerror(errno);
    close(fd_);
    fd_ = -1;
    throw std::runtime_error(why);
  };
  // As LCM's own receive socket: several processes on one host share the port.
  const int one = 1;
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0) fail("SO_REUSEADDR");
#ifdef SO_REUSEPORT
  setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one);  // not needed on Linux
#endif
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) fail("bind()");
  ip_mreq mreq{};
  mreq.imr_multiaddr = group_addr;
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0)
    fail("joining the multicast group");
  // Room for a few seconds of the sim's own streams between two reads (paused, slow waits).
  const int rcvbuf = 2 << 20;
  setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  const int flags = fcntl(fd_, F_GETFL, 0);
  if (flags < 0 || fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0) fail("O_NONBLOCK");

  buffers_.assign(kBatch, std::vector<char>(kMaxDatagramBytes));
  iov_.resize(kBatch);
  msgs_.resize(kBatch);
  for (size_t i = 0; i < kBatch; ++i) {
    iov_[i].iov_base = buffers_[i].data();
    iov_[i].iov_len = buffers_[i].size();
    std::memset(&msgs_[i], 0, sizeof msgs_[i]);
    msgs_[i].msg_hdr.msg_iov = &iov_[i];
    msgs_[i].msg_hdr.msg_iovlen = 1;
  }
}

UdpmReceiveSocket::~UdpmReceiveSocket() {
  if (fd_ >= 0) close(fd_);
}

void UdpmReceiveSocket::subscribe(const std::string& channel, Handler handler) {
  handlers_.emplace_back(channel, std::move(handler));
}

int UdpmReceiveSocket::readBatch() {
  const int n = recvmmsg(fd_, msgs_.data(), kBatch, MSG_DONTWAIT, nullptr);
  if (n <= 0) return 0;
  for (int i = 0; i < n; ++i) {  // larger than any LCM datagram: read as unreadable
    if (msgs_[i].msg_hdr.msg_flags & MSG_TRUNC) msgs_[i].msg_len = 0;
  }
  next_ = 0;
  count_ = static_cast<size_t>(n);
  batch_utime_ = nowUtime();
  return n;
}

bool UdpmReceiveSocket::dispatch(const char* data, size_t size) {
  if (size < kShortHeaderBytes + 1) {
    ++malformed_;
    return false;
  }
  const uint32_t magic = readBigEndian32(data);
  if (magic != kShortMagic) {
    ++malformed_;  // "LC03" fragments of large messages included: no command is that large
    return false;
  }
  const char* channel = data + kShortHeaderBytes;
  const void* nul = std::memchr(channel, '\0', size - kShortHeaderBytes);
  if (nul == nullptr) {
    ++malformed_;
    return false;
  }
  const size_t channel_len = static_cast<const char*>(nul) - channel;
  const char* payload = channel + channel_len + 1;
  const size_t payload_size = size - kShortHeaderBytes - channel_len - 1;
  bool handled = false;
  for (const auto& h : handlers_) {
    if (h.first.size() != channel_len || std::memcmp(h.first.data(), channel, channel_len) != 0)
      continue;
    lcm::ReceiveBuffer rbuf{};
    rbuf.data = const_cast<char*>(payload);
    rbuf.data_size = static_cast<uint32_t>(payload_size);
    rbuf.recv_utime = batch_utime_;
    h.second(&rbuf, h.first);
    handled = true;
  }
  if (probing_ && channel_len == std::strlen(kSelfTestChannel) &&
      std::memcmp(channel, kSelfTestChannel, channel_len) == 0)
    probe_seen_ = true;
  return handled;
}

int UdpmReceiveSocket::handle(int timeout_ms, int max_datagrams) {
  if (fd_ < 0) return -1;
  if (next_ >= count_ && timeout_ms > 0) {
    pollfd p{fd_, POLLIN, 0};
    const int r = poll(&p, 1, timeout_ms);
    if (r < 0) return -1;
    if (r == 0) return 0;
  }
  int calls = 0;
  for (int read = 0; read < max_datagrams; ++read) {
    if (next_ >= count_ && readBatch() == 0) break;
    const size_t i = next_++;
    if (dispatch(buffers_[i].data(), msgs_[i].msg_len)) ++calls;
  }
  return calls;
}

std::unique_ptr<UdpmReceiveSocket> UdpmReceiveSocket::openSelfTested(const std::string& url,
                                                                     lcm::LCM& lcm) {
  auto socket = std::make_unique<UdpmReceiveSocket>(url);
  if (!socket->selfTest(lcm, 500))
    throw std::runtime_error("multicast did not loop back: self test failed");
  return socket;
}

bool UdpmReceiveSocket::selfTest(lcm::LCM& lcm, int timeout_ms) {
  probing_ = true;
  probe_seen_ = false;
  if (lcm.publish(kSelfTestChannel, "", 0) != 0) {
    probing_ = false;
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!probe_seen_) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    if (handle(static_cast<int>(left.count()), 1 << 20) < 0) break;
  }
  probing_ = false;
  return probe_seen_;
}

}  // namespace lcm_io
}  // namespace robust_grasp_primitive
