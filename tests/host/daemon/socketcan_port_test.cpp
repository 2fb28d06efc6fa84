// The SocketCAN port (host/can): conversions to and from the kernel's frame layout, error-frame
// texts, and the messages of a failed open. The build machines' kernel has no CAN support, so
// opening fails here with the "no CAN support" message; on a kernel with CAN it fails with "no
// such interface" for a name that does not exist. Sending and receiving on a real interface is
// tested in the CAN VM (tests/vm/daemon_vcan.sh).
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include "ltp/can/socketcan_port.hpp"

namespace {

using ltp::can::from_kernel;
using ltp::can::to_kernel;
using ltp::protocol::CanFrame;

CanFrame frame(uint32_t id, uint8_t length, bool fd = false, bool extended = false,
               bool brs = false) {
  CanFrame f;
  f.id = id;
  f.length = length;
  f.fd = fd;
  f.extended = extended;
  f.bit_rate_switch = brs;
  for (uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<uint8_t>(0xA0 + i);
  return f;
}

void expect_same(const CanFrame& a, const CanFrame& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.extended, b.extended);
  EXPECT_EQ(a.fd, b.fd);
  EXPECT_EQ(a.bit_rate_switch, b.bit_rate_switch);
  ASSERT_EQ(a.length, b.length);
  EXPECT_EQ(std::memcmp(a.data, b.data, a.length), 0);
}

TEST(SocketCanConversion, ClassicStandardRoundTrip) {
  const CanFrame f = frame(0x203, 8);
  canfd_frame k{};
  ASSERT_EQ(to_kernel(f, k), static_cast<std::size_t>(CAN_MTU));
  EXPECT_EQ(k.can_id, 0x203u);
  EXPECT_EQ(k.len, 8);
  EXPECT_EQ(k.data[7], 0xA7);
  CanFrame back;
  ASSERT_TRUE(from_kernel(k, CAN_MTU, back));
  expect_same(f, back);
}

TEST(SocketCanConversion, FdWithBitRateSwitchAndExtendedId) {
  const CanFrame f = frame(0x1F334455, 64, true, true, true);
  canfd_frame k{};
  ASSERT_EQ(to_kernel(f, k), static_cast<std::size_t>(CANFD_MTU));
  EXPECT_EQ(k.can_id, 0x1F334455u | CAN_EFF_FLAG);
  EXPECT_EQ(k.flags & CANFD_BRS, CANFD_BRS);
  EXPECT_EQ(k.flags & CANFD_FDF, CANFD_FDF);
  CanFrame back;
  ASSERT_TRUE(from_kernel(k, CANFD_MTU, back));
  expect_same(f, back);
}

TEST(SocketCanConversion, ShortFdFrameStaysFd) {
  const CanFrame f = frame(0x080, 1, true, false, true);
  canfd_frame k{};
  ASSERT_EQ(to_kernel(f, k), static_cast<std::size_t>(CANFD_MTU));
  CanFrame back;
  ASSERT_TRUE(from_kernel(k, CANFD_MTU, back));
  expect_same(f, back);
}

TEST(SocketCanConversion, MalformedFramesAreRejected) {
  canfd_frame k{};
  EXPECT_EQ(to_kernel(frame(0x800, 1), k), 0u);         // 12-bit id on a standard frame
  EXPECT_EQ(to_kernel(frame(0x100, 9), k), 0u);         // 9 bytes classic
  EXPECT_EQ(to_kernel(frame(0x100, 13, true), k), 0u);  // 13 bytes: no FD DLC
  EXPECT_EQ(to_kernel(frame(0x100, 8, false, false, true), k), 0u);  // BRS on classic
}

TEST(SocketCanConversion, KernelFramesTheProtocolDoesNotUseAreRejected) {
  CanFrame out = frame(0x7, 2);
  const CanFrame before = out;
  canfd_frame k{};
  k.can_id = 0x123 | CAN_RTR_FLAG;
  EXPECT_FALSE(from_kernel(k, CAN_MTU, out));
  k.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  EXPECT_FALSE(from_kernel(k, CAN_MTU, out));
  k.can_id = 0x123;
  k.len = 9;  // classic with 9 bytes
  EXPECT_FALSE(from_kernel(k, CAN_MTU, out));
  k.len = 13;  // FD length without a DLC
  EXPECT_FALSE(from_kernel(k, CANFD_MTU, out));
  k.len = 8;
  EXPECT_FALSE(from_kernel(k, 10, out));  // a short read
  expect_same(before, out);               // untouched
}

TEST(SocketCanErrorFrames, DescribedInWords) {
  uint8_t data[8] = {};
  EXPECT_EQ(ltp::can::describe_error_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, data, 8), "bus-off");
  EXPECT_NE(ltp::can::describe_error_frame(CAN_ERR_FLAG | CAN_ERR_ACK, data, 8)
                .find("no acknowledgement"),
            std::string::npos);
  data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  EXPECT_EQ(ltp::can::describe_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, data, 8), "error passive");
  EXPECT_EQ(ltp::can::describe_error_frame(CAN_ERR_FLAG, data, 8), "unclassified error frame");
}

bool kernel_has_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

TEST(SocketCanOpen, FailureSaysWhy) {
  try {
    ltp::can::SocketCanPort port("ltpnosuch0");
    FAIL() << "opened a nonexistent interface";
  } catch (const ltp::can::CanError& e) {
    const std::string what = e.what();
    if (kernel_has_can()) {
      EXPECT_EQ(what, "no such interface 'ltpnosuch0'");
    } else {
      EXPECT_EQ(what.rfind("kernel has no CAN support (socket(PF_CAN) failed: ", 0), 0u) << what;
    }
  }
}

TEST(SocketCanOpen, BadNamesAreRefusedBeforeTheKernelIsAsked) {
  EXPECT_THROW(ltp::can::SocketCanPort(""), ltp::can::CanError);
  try {
    ltp::can::SocketCanPort port("a_name_longer_than_ifnamsiz");
    FAIL();
  } catch (const ltp::can::CanError& e) {
    EXPECT_NE(std::string(e.what()).find("bad interface name"), std::string::npos);
  }
}

}  // namespace
