// TEST-ONLY bus for the daemon's tests: FrameIo over two queues. The test puts the frames the
// joints would send into `incoming` and reads what the daemon sent from `sent`; with
// refuse_sends every send fails, as a full kernel queue does.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "ltp/daemon/daemon.hpp"
#include "ltp/protocol/frame.hpp"

namespace ltp::daemon::testing {

class MemoryBus final : public FrameIo {
 public:
  bool receive(protocol::CanFrame& f) override {
    if (incoming.empty()) return false;
    f = incoming.front();
    incoming.pop_front();
    return true;
  }
  bool send(const protocol::CanFrame& f) override {
    if (refuse_sends) return false;
    sent.push_back(f);
    return true;
  }
  std::string describe() const override { return "memory\n"; }
  std::deque<protocol::CanFrame> incoming;
  std::vector<protocol::CanFrame> sent;
  bool refuse_sends = false;
};

}  // namespace ltp::daemon::testing
