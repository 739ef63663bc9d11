// sd_notify through libsystemd, received on a datagram socket this test binds itself and names
// in NOTIFY_SOCKET, as systemd does for a Type=notify unit (sd_notify(3)).
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <string>

#include "service_notify.hpp"

using plcrt::cli::NotifyResult;
using plcrt::cli::ServiceNotify;

namespace {

class NotifySocket : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = "/tmp/plcrt_notify_" + std::to_string(::getpid()) + ".sock";
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(fd_, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof(addr.sun_path) - 1);
    ASSERT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0) << std::strerror(errno);
    timeval tv{2, 0};  // a message that never comes fails the test instead of hanging it
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
  }
  void TearDown() override {
    ::unsetenv("NOTIFY_SOCKET");
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  std::string receive() {
    char buf[4096];
    const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    return n < 0 ? std::string("<nothing: ") + std::strerror(errno) + ">" : std::string(buf, static_cast<size_t>(n));
  }
  std::string path_;
  int fd_ = -1;
};

}  // namespace

TEST_F(NotifySocket, MessagesOfTheProtocol) {
  EXPECT_TRUE(ServiceNotify::enabled());
  EXPECT_EQ(ServiceNotify::ready(), NotifyResult::Sent);
  EXPECT_EQ(receive(), "READY=1");
  EXPECT_EQ(ServiceNotify::watchdog(), NotifyResult::Sent);
  EXPECT_EQ(receive(), "WATCHDOG=1");
  EXPECT_EQ(ServiceNotify::status("scanning at 1 kHz"), NotifyResult::Sent);
  EXPECT_EQ(receive(), "STATUS=scanning at 1 kHz");
  EXPECT_EQ(ServiceNotify::stopping(), NotifyResult::Sent);
  EXPECT_EQ(receive(), "STOPPING=1");
}

TEST_F(NotifySocket, StatusIsOneLine) {
  ASSERT_EQ(ServiceNotify::status("fault\nlatched\r\n"), NotifyResult::Sent);
  EXPECT_EQ(receive(), "STATUS=fault latched  ");
}

TEST_F(NotifySocket, ASocketThatIsGoneIsAFailureNotACrash) {
  ::setenv("NOTIFY_SOCKET", "/tmp/plcrt_no_such_socket_here", 1);
  EXPECT_EQ(ServiceNotify::ready(), NotifyResult::Failed);
}

TEST(ServiceNotifyOff, NoSocketIsANoOp) {
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(ServiceNotify::enabled());
  EXPECT_EQ(ServiceNotify::ready(), NotifyResult::NotUnderSystemd);
  EXPECT_EQ(ServiceNotify::watchdog(), NotifyResult::NotUnderSystemd);
  EXPECT_EQ(ServiceNotify::status("x"), NotifyResult::NotUnderSystemd);
  EXPECT_EQ(ServiceNotify::stopping(), NotifyResult::NotUnderSystemd);
}

TEST(ServiceNotifyOff, WatchdogInterval) {
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  EXPECT_FALSE(ServiceNotify::watchdog_interval().has_value());
  // WatchdogSec=2s: systemd sets WATCHDOG_USEC=2000000 and WATCHDOG_PID to the main process.
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  ASSERT_TRUE(ServiceNotify::watchdog_interval().has_value());
  EXPECT_EQ(ServiceNotify::watchdog_interval()->count(), 2000000);
  // For another process (a child that inherited the environment): not ours to ping.
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_FALSE(ServiceNotify::watchdog_interval().has_value());
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
}

TEST(ServiceNotifyOff, JournalStreamIsRecognisedByDeviceAndInode) {
  const std::string p = "/tmp/plcrt_journal_" + std::to_string(::getpid());
  const int fd = ::open(p.c_str(), O_CREAT | O_WRONLY | O_CLOEXEC, 0600);
  ASSERT_GE(fd, 0);
  struct stat st {};
  ASSERT_EQ(::fstat(fd, &st), 0);
  ::unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(ServiceNotify::is_journal_stream(fd));
  ::setenv("JOURNAL_STREAM", (std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino)).c_str(), 1);
  EXPECT_TRUE(ServiceNotify::is_journal_stream(fd));
  ::setenv("JOURNAL_STREAM", (std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1)).c_str(), 1);
  EXPECT_FALSE(ServiceNotify::is_journal_stream(fd));
  ::setenv("JOURNAL_STREAM", "garbage", 1);
  EXPECT_FALSE(ServiceNotify::is_journal_stream(fd));
  ::unsetenv("JOURNAL_STREAM");
  ::close(fd);
  ::unlink(p.c_str());
  EXPECT_STREQ(ServiceNotify::journal_prefix(3), "<3>");
  EXPECT_STREQ(ServiceNotify::journal_prefix(4), "<4>");
  EXPECT_STREQ(ServiceNotify::journal_prefix(6), "<6>");
}
