#include "ltp/can/socketcan_port.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ltp::can {
namespace {

std::string errno_text(int err) {
  return std::strerror(err);
}

}  // namespace

std::size_t to_kernel(const protocol::CanFrame& frame, ::canfd_frame& out) {
  if (!protocol::is_well_formed(frame)) return 0;
  ::canfd_frame k{};
  k.can_id =
      frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  k.len = frame.length;
  std::memcpy(k.data, frame.data, frame.length);
  if (frame.fd) {
    // CANFD_FDF marks the frame as FD even when it is 8 bytes or less (kernels >= 5.14 read it).
    k.flags = static_cast<uint8_t>(CANFD_FDF | (frame.bit_rate_switch ? CANFD_BRS : 0));
    out = k;
    return CANFD_MTU;
  }
  out = k;
  return CAN_MTU;
}

bool from_kernel(const ::canfd_frame& in, std::size_t bytes_read, protocol::CanFrame& out) {
  if (bytes_read != CAN_MTU && bytes_read != CANFD_MTU) return false;
  if (in.can_id & (CAN_RTR_FLAG | CAN_ERR_FLAG)) return false;
  protocol::CanFrame f;
  f.extended = (in.can_id & CAN_EFF_FLAG) != 0;
  f.id = in.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.fd = bytes_read == CANFD_MTU;
  f.bit_rate_switch = f.fd && (in.flags & CANFD_BRS) != 0;
  f.length = in.len;
  if (f.length > (f.fd ? protocol::kFdMaxLength : protocol::kClassicMaxLength)) return false;
  if (!protocol::is_well_formed(f)) return false;
  std::memcpy(f.data, in.data, f.length);
  out = f;
  return true;
}

std::string describe_error_frame(uint32_t can_id, const uint8_t* data, uint8_t length) {
  std::string text;
  auto add = [&](const char* what) {
    if (!text.empty()) text += ", ";
    text += what;
  };
  const uint32_t cls = can_id & CAN_ERR_MASK;
  if (cls & CAN_ERR_TX_TIMEOUT) add("transmit timeout");
  if (cls & CAN_ERR_LOSTARB) add("lost arbitration");
  if (cls & CAN_ERR_CRTL) {
    const uint8_t d1 = length > 1 ? data[1] : 0;
    if (d1 & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW))
      add("controller buffer overflow");
    if (d1 & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) add("error warning level");
    if (d1 & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) add("error passive");
    if (d1 == 0) add("controller problem");
  }
  if (cls & CAN_ERR_PROT) add("protocol violation");
  if (cls & CAN_ERR_TRX) add("transceiver problem");
  if (cls & CAN_ERR_ACK) add("no acknowledgement (no other node on the bus?)");
  if (cls & CAN_ERR_BUSOFF) add("bus-off");
  if (cls & CAN_ERR_BUSERROR) add("bus error");
  if (cls & CAN_ERR_RESTARTED) add("controller restarted");
  if (text.empty()) text = "unclassified error frame";
  return text;
}

SocketCanPort::SocketCanPort(const std::string& interface, PortOptions options)
    : interface_(interface), options_(options) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    throw CanError("bad interface name '" + interface + "' (1 to " + std::to_string(IFNAMSIZ - 1) +
                   " characters)");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      throw CanError("kernel has no CAN support (socket(PF_CAN) failed: " + errno_text(err) +
                     "; load the can and can-raw modules)");
    }
    throw CanError("socket(PF_CAN) failed: " + errno_text(err));
  }
  // From here on a throw must close the socket.
  auto fail = [&](const std::string& message) {
    ::close(fd_);
    fd_ = -1;
    throw CanError(message);
  };
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    if (err == ENODEV) fail("no such interface '" + interface + "'");
    fail("cannot look up interface '" + interface + "': " + errno_text(err));
  }
  const int index = ifr.ifr_ifindex;
  if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
    fail("interface '" + interface + "' is down (ip link set " + interface + " up)");
  }
  if (::ioctl(fd_, SIOCGIFMTU, &ifr) == 0) {
    if (ifr.ifr_mtu != CAN_MTU && ifr.ifr_mtu != CANFD_MTU) {
      fail("interface '" + interface + "' is not a CAN interface (MTU " +
           std::to_string(ifr.ifr_mtu) + ")");
    }
    if (options.fd && ifr.ifr_mtu != CANFD_MTU) {
      fail("interface '" + interface + "' is not CAN FD capable (MTU " +
           std::to_string(ifr.ifr_mtu) + ", CAN FD needs 72: ip link set " + interface +
           " mtu 72)");
    }
  }
  if (options.fd) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      fail("kernel has no CAN FD support (CAN_RAW_FD_FRAMES: " + errno_text(errno) + ")");
    }
  }
  if (options.receive_own) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) < 0) {
      fail("CAN_RAW_RECV_OWN_MSGS: " + errno_text(errno));
    }
  }
  {
    // The kernel reports, with every frame read, how many it dropped on this socket's full
    // receive queue: counted, not silent.
    const int on = 1;
    if (::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0)
      fail("SO_RXQ_OVFL: " + errno_text(errno));
  }
  if (options.timestamps) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0)
      fail("SO_TIMESTAMPNS: " + errno_text(errno));
  }
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                                  CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                                  CAN_ERR_RESTARTED;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    fail("CAN_RAW_ERR_FILTER: " + errno_text(errno));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    fail("cannot bind to interface '" + interface + "': " + errno_text(errno));
  }
}

SocketCanPort::~SocketCanPort() {
  if (fd_ >= 0) ::close(fd_);
}

SocketCanPort::SocketCanPort(SocketCanPort&& other) noexcept
    : interface_(std::move(other.interface_)),
      options_(other.options_),
      fd_(std::exchange(other.fd_, -1)),
      counters_(other.counters_),
      last_error_frame_(std::move(other.last_error_frame_)) {}

void SocketCanPort::set_filters(std::span<const IdFilter> filters) {
  constexpr std::size_t kMaxFilters = 64;
  if (filters.size() > kMaxFilters) throw CanError("too many CAN filters (at most 64)");
  can_filter k[kMaxFilters] = {};
  for (std::size_t i = 0; i < filters.size(); ++i) {
    k[i].can_id = filters[i].id;
    k[i].can_mask = filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;  // standard data frames only
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : k,
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
    throw CanError("CAN_RAW_FILTER on '" + interface_ + "': " + errno_text(errno));
  }
}

bool SocketCanPort::receive(protocol::CanFrame& out, int64_t* arrival_realtime_ns) {
  for (;;) {
    if (arrival_realtime_ns != nullptr) *arrival_realtime_ns = 0;
    ::canfd_frame k{};
    iovec iov{&k, sizeof k};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(uint32_t)) + CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EAGAIN || err == EWOULDBLOCK) return false;
      if (err == EINTR) continue;
      if (err == ENETDOWN) throw CanError("interface '" + interface_ + "' went down");
      if (err == ENODEV) throw CanError("interface '" + interface_ + "' disappeared");
      throw CanError("read from '" + interface_ + "': " + errno_text(err));
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        counters_.receive_queue_drops = dropped;  // cumulative in the kernel
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS &&
                 arrival_realtime_ns != nullptr) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        *arrival_realtime_ns = static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
      }
    }
    const auto bytes = static_cast<std::size_t>(n);
    if (bytes >= CAN_MTU && (k.can_id & CAN_ERR_FLAG)) {
      ++counters_.error_frames;
      last_error_frame_ = describe_error_frame(k.can_id, k.data, k.len);
      continue;
    }
    if (!from_kernel(k, bytes, out)) {
      ++counters_.rejected_frames;
      continue;
    }
    ++counters_.frames_received;
    return true;
  }
}

bool SocketCanPort::send(const protocol::CanFrame& frame) {
  if (frame.fd && !options_.fd) {
    throw CanError("cannot send an FD frame (id 0x" + std::to_string(frame.id) +
                   ") on classic port '" + interface_ + "'");
  }
  ::canfd_frame k{};
  const std::size_t bytes = to_kernel(frame, k);
  if (bytes == 0) {
    throw CanError("frame id " + std::to_string(frame.id) + " length " +
                   std::to_string(frame.length) + " is not a well-formed CAN frame");
  }
  for (;;) {
    const ssize_t n = ::write(fd_, &k, bytes);
    if (n == static_cast<ssize_t>(bytes)) {
      ++counters_.frames_sent;
      return true;
    }
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK) {
        ++counters_.send_queue_full;
        return false;
      }
      if (err == ENETDOWN) throw CanError("interface '" + interface_ + "' went down");
      throw CanError("write to '" + interface_ + "': " + errno_text(err));
    }
    throw CanError("short write to '" + interface_ + "'");
  }
}

bool SocketCanPort::wait_readable(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw CanError("poll on '" + interface_ + "': " + errno_text(errno));
    return r > 0;
  }
}

}  // namespace ltp::can
