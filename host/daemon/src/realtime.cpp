#include "ltp/daemon/realtime.hpp"

#include <cerrno>
#include <cstring>

#include <sched.h>
#include <sys/mman.h>

namespace ltp::daemon {

std::string apply_fifo_priority(int priority) {
  if (priority < 1 || priority > 99)
    return "SCHED_FIFO priority " + std::to_string(priority) + " is not in 1..99";
  sched_param p{};
  p.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    const int err = errno;
    std::string why = std::strerror(err);
    if (err == EPERM) why += " (needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least the priority)";
    return "could not switch to SCHED_FIFO priority " + std::to_string(priority) + ": " + why +
           "; running with the normal scheduler";
  }
  return "";
}

std::string lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int err = errno;
    std::string why = std::strerror(err);
    if (err == EPERM || err == ENOMEM) why += " (needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK)";
    return "could not lock memory: " + why + "; page faults may delay cycles";
  }
  return "";
}

}  // namespace ltp::daemon
