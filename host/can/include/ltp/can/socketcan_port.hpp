// A SocketCAN raw socket on one interface, classic CAN or CAN FD, for the host daemon and the
// simulated joints (ltp-joint-sim): the same frames as on real boards, through the kernel's CAN
// stack. Nonblocking: receive() returns at once when the queue is empty, so a cycle can drain
// everything that arrived since the last one; send() never waits either (a full transmit queue
// is counted and reported, not waited out, because a late frame is worth less than the next
// cycle's).
//
// Opening checks everything a user can get wrong and says which it was:
//   "kernel has no CAN support (socket(PF_CAN) failed: Address family not supported by protocol)"
//   "no such interface 'can7'"
//   "interface 'vcan0' is down (ip link set vcan0 up)"
//   "interface 'can0' is not CAN FD capable (MTU 16, CAN FD needs 72: ip link set can0 mtu 72)"
// Error frames (bus-off, controller problems, no acknowledgement) are received, counted and
// turned into text; they are never handed out as data frames.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "ltp/protocol/frame.hpp"

struct canfd_frame;

namespace ltp::can {

struct CanError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Conversions between the protocol's frame and the kernel's struct canfd_frame (which also
// holds classic frames: the first 16 bytes are a struct can_frame). to_kernel() rejects a frame
// that is not well formed (protocol::is_well_formed) and returns the number of bytes to write
// (CAN_MTU or CANFD_MTU), or 0 when rejected. from_kernel() takes the number of bytes read and
// rejects remote frames, error frames and impossible lengths (returns false, `out` untouched).
std::size_t to_kernel(const protocol::CanFrame& frame, ::canfd_frame& out);
bool from_kernel(const ::canfd_frame& in, std::size_t bytes_read, protocol::CanFrame& out);

struct PortCounters {
  uint64_t frames_received = 0;
  uint64_t frames_sent = 0;
  uint64_t send_queue_full = 0;  // send() found the queue full (ENOBUFS / EAGAIN): frame dropped
  uint64_t error_frames = 0;     // kernel error frames (bus-off, controller, no ack, ...)
  uint64_t rejected_frames = 0;  // remote frames, FD frames on a classic port, bad lengths
  // Frames the kernel dropped because this socket's receive queue was full (SO_RXQ_OVFL: the
  // host did not read fast enough), since the socket was opened.
  uint64_t receive_queue_drops = 0;
};

struct PortOptions {
  bool fd = true;            // CAN FD frames (CAN_RAW_FD_FRAMES); false: classic only
  bool receive_own = false;  // also receive the frames this socket sent (tests)
  bool timestamps =
      false;  // the kernel stamps each received frame (SO_TIMESTAMPNS, CLOCK_REALTIME)
};

struct IdFilter {
  uint32_t id = 0;
  uint32_t mask = 0;  // standard identifiers: bits of 0x7FF that must match
};

class SocketCanPort {
 public:
  // Throws CanError with one of the messages above.
  SocketCanPort(const std::string& interface, PortOptions options = {});
  ~SocketCanPort();
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;
  SocketCanPort(SocketCanPort&& other) noexcept;
  SocketCanPort& operator=(SocketCanPort&&) = delete;

  // Only frames matching one of the filters are received (an empty list receives everything).
  // Throws CanError when the kernel refuses the list.
  void set_filters(std::span<const IdFilter> filters);

  // The next received data frame, if any (never blocks). Throws CanError on a socket error
  // other than "nothing there" (e.g. the interface went away: ENETDOWN, ENODEV).
  // With PortOptions::timestamps, *arrival_realtime_ns gets the kernel's CLOCK_REALTIME stamp
  // of the frame's arrival (0 when the kernel gave none).
  bool receive(protocol::CanFrame& out, int64_t* arrival_realtime_ns = nullptr);
  // Sends one frame without blocking. Returns false and counts send_queue_full when the
  // transmit queue is full. Throws CanError for a frame the port cannot send (not well formed,
  // FD on a classic port) or another socket error.
  bool send(const protocol::CanFrame& frame);

  // Waits up to timeout_ms (-1: forever) for a frame to arrive; true if one is there.
  bool wait_readable(int timeout_ms);

  const PortCounters& counters() const { return counters_; }
  // The most recent error frame in words ("bus-off", "no acknowledgement", ...), or "".
  const std::string& last_error_frame() const { return last_error_frame_; }
  const std::string& interface() const { return interface_; }
  bool fd() const { return options_.fd; }
  int native_handle() const { return fd_; }

 private:
  std::string interface_;
  PortOptions options_;
  int fd_ = -1;
  PortCounters counters_;
  std::string last_error_frame_;
};

// What an error frame says, in words (from linux/can/error.h's class bits).
std::string describe_error_frame(uint32_t can_id, const uint8_t* data, uint8_t length);

}  // namespace ltp::can
