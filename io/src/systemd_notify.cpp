#include "earshot/io/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdint>

namespace earshot::io {

SystemdNotifier::SystemdNotifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_ = std::chrono::microseconds(usec / 2);  // ping twice per period, as advised
  }
}

void SystemdNotifier::ready() const { sd_notify(0, "READY=1"); }
void SystemdNotifier::status(const std::string& text) const {
  sd_notify(0, ("STATUS=" + text).c_str());
}
void SystemdNotifier::stopping() const { sd_notify(0, "STOPPING=1"); }
void SystemdNotifier::watchdog() const { sd_notify(0, "WATCHDOG=1"); }

}  // namespace earshot::io
