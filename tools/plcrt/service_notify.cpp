#include "service_notify.hpp"

#include <sys/stat.h>
#include <systemd/sd-daemon.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace plcrt::cli {
namespace {

NotifyResult send(const std::string& msg) {
  const int rc = sd_notify(0, msg.c_str());
  return rc > 0 ? NotifyResult::Sent : rc == 0 ? NotifyResult::NotUnderSystemd : NotifyResult::Failed;
}

}  // namespace

bool ServiceNotify::enabled() {
  const char* s = std::getenv("NOTIFY_SOCKET");
  return s != nullptr && *s != '\0';
}

NotifyResult ServiceNotify::ready() { return send("READY=1"); }
NotifyResult ServiceNotify::watchdog() { return send("WATCHDOG=1"); }
NotifyResult ServiceNotify::stopping() { return send("STOPPING=1"); }

NotifyResult ServiceNotify::status(std::string_view text) {
  std::string msg = "STATUS=";
  for (const char ch : text) msg += (ch == '\n' || ch == '\r') ? ' ' : ch;
  return send(msg);
}

std::optional<std::chrono::microseconds> ServiceNotify::watchdog_interval() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) return std::nullopt;
  return std::chrono::microseconds(static_cast<std::chrono::microseconds::rep>(usec));
}

bool ServiceNotify::is_journal_stream(int fd) {
  const char* js = std::getenv("JOURNAL_STREAM");
  if (js == nullptr) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(js, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (fstat(fd, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev && static_cast<unsigned long long>(st.st_ino) == ino;
}

const char* ServiceNotify::journal_prefix(int syslog_priority) {
  switch (syslog_priority) {
    case 0: return SD_EMERG;
    case 1: return SD_ALERT;
    case 2: return SD_CRIT;
    case 3: return SD_ERR;
    case 4: return SD_WARNING;
    case 5: return SD_NOTICE;
    case 6: return SD_INFO;
    default: return SD_DEBUG;
  }
}

}  // namespace plcrt::cli
