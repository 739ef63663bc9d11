#pragma once
// The service manager's notification protocol (sd_notify(3), libsystemd): `plcrt run` under the
// plcrt@.service unit (Type=notify, WatchdogSec) says when it is ready, pings the watchdog and
// says when it stops. Outside systemd NOTIFY_SOCKET is unset and every call is a no-op.
//
// Not for the scan thread: sd_notify opens a socket and sends a datagram. The service thread
// (or the watchdog) calls these; the scan thread only publishes that it is alive.
#include <chrono>
#include <optional>
#include <string_view>

namespace plcrt::cli {

enum class NotifyResult { Sent, NotUnderSystemd, Failed };

class ServiceNotify {
 public:
  // True when NOTIFY_SOCKET is set (the process runs under a Type=notify unit).
  static bool enabled();
  // READY=1: start-up done, the scan runs. systemd starts the watchdog clock from here.
  static NotifyResult ready();
  // WATCHDOG=1: the scan is alive. Send at least every watchdog_interval() / 2.
  static NotifyResult watchdog();
  // STOPPING=1: a clean stop has begun (safe outputs are being written).
  static NotifyResult stopping();
  // STATUS=...: one line for `systemctl status`; line breaks become spaces (the protocol is one
  // assignment per line).
  static NotifyResult status(std::string_view text);
  // WatchdogSec of the unit (WATCHDOG_USEC, checked against WATCHDOG_PID); nullopt when the
  // watchdog is off.
  static std::optional<std::chrono::microseconds> watchdog_interval();
  // True when file descriptor fd is connected to the journal (JOURNAL_STREAM names its device
  // and inode, systemd.exec(5)): log lines then go without timestamps (journald adds its own) and
  // with a "<N>" syslog priority prefix.
  static bool is_journal_stream(int fd);
  // The sd-daemon(3) prefix of a level: "<3>" error, "<4>" warning, "<6>" info.
  static const char* journal_prefix(int syslog_priority);
};

}  // namespace plcrt::cli
