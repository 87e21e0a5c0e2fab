#include "earshot/io/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace earshot::io {

namespace {

void add_warning(RealtimeResult& result, const std::string& text) {
  result.ok = false;
  if (!result.warning.empty()) result.warning += "; ";
  result.warning += text;
}

}  // namespace

RealtimeResult lock_memory() {
  RealtimeResult result;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int error = errno;
    add_warning(result, std::string("cannot lock memory (mlockall: ") + std::strerror(error) +
                            "); page faults may delay audio" +
                            (error == ENOMEM || error == EPERM
                                 ? " (raise LimitMEMLOCK or grant CAP_IPC_LOCK)"
                                 : ""));
  }
  return result;
}

RealtimeResult configure_this_thread(const std::string& name, int priority, int cpu) {
  RealtimeResult result;
  const pthread_t self = pthread_self();
  pthread_setname_np(self, name.substr(0, 15).c_str());
  if (priority > 0) {
    sched_param param{};
    param.sched_priority = priority;
    if (const int error = pthread_setschedparam(self, SCHED_FIFO, &param); error != 0) {
      add_warning(result, "thread '" + name + "': cannot use SCHED_FIFO priority " +
                              std::to_string(priority) + " (" + std::strerror(error) + ")" +
                              (error == EPERM ? "; running with normal scheduling (grant "
                                                "CAP_SYS_NICE or raise LimitRTPRIO)"
                                              : ""));
    }
  }
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(cpu), &set);
    if (const int error = pthread_setaffinity_np(self, sizeof set, &set); error != 0) {
      add_warning(result, "thread '" + name + "': cannot pin to CPU " + std::to_string(cpu) + " (" +
                              std::strerror(error) + ")");
    }
  }
  return result;
}

}  // namespace earshot::io
