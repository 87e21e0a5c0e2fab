#pragma once
// systemd's notification protocol (sd_notify): READY=1, STATUS=, WATCHDOG=1,
// STOPPING=1. Without NOTIFY_SOCKET (not started by systemd) every call is a no-op.

#include <chrono>
#include <optional>
#include <string>

namespace earshot::io {

class SystemdNotifier {
 public:
  SystemdNotifier();

  void ready() const;
  void status(const std::string& text) const;
  void stopping() const;
  void watchdog() const;

  // The interval at which watchdog() must be called (half of WATCHDOG_USEC), if asked.
  std::optional<std::chrono::microseconds> watchdog_interval() const { return watchdog_; }

 private:
  std::optional<std::chrono::microseconds> watchdog_;
};

}  // namespace earshot::io
