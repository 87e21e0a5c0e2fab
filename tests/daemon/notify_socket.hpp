#pragma once
// A datagram socket bound at `path`, as systemd's NOTIFY_SOCKET: earshotd's READY=1,
// STATUS=, WATCHDOG=1 and STOPPING=1 arrive on it. recv() gives up after `timeout_ms`.

#include <filesystem>

namespace earshot::testing {

// The socket's descriptor, or -1 when it cannot be created or bound.
int bind_notify_socket(const std::filesystem::path& path, int timeout_ms);

}  // namespace earshot::testing
