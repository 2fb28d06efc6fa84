// Optional real-time settings of the daemon's process: SCHED_FIFO at a priority and locked
// memory (mlockall of current and future pages, so no page fault stalls a cycle). Neither is
// required; when the process may not use them (no CAP_SYS_NICE / CAP_IPC_LOCK, RLIMIT_RTPRIO 0)
// the daemon runs on and says so: the returned text is the warning ("" when applied).
#pragma once

#include <string>

namespace ltp::daemon {

std::string apply_fifo_priority(int priority);  // 1..99
std::string lock_memory();

}  // namespace ltp::daemon
