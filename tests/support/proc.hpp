#pragma once
// `plcrt` as a child process (the service and DDS tests): started with its output in files,
// waited for with a bound, its output searched while it runs.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace plcrt_service {
namespace fs = std::filesystem;


inline fs::path tmpdir() {
  static const fs::path p = [] {
    fs::path x = fs::temp_directory_path() / ("plcrt_service_" + std::to_string(::getpid()));
    // Fresh: a process id is reused, and a folder left by an earlier process of the same id
    // holds output files whose old text a wait_for_output() would find before the child
    // truncates them.
    std::error_code ec;
    fs::remove_all(x, ec);
    fs::create_directories(x);
    return x;
  }();
  return p;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = tmpdir() / name;
  std::ofstream(p) << text;
  return p;
}

struct Proc {
  pid_t pid = -1;
  fs::path out, err;
  int code = -1;      // exit code, or 128 + signal
  std::string stdout_text, stderr_text;

  // Waits at most `limit`; kills it (and fails the test) past that.
  void wait(std::chrono::seconds limit = std::chrono::seconds(60)) {
    const auto t0 = std::chrono::steady_clock::now();
    int status = 0;
    while (true) {
      const pid_t r = waitpid(pid, &status, WNOHANG);
      if (r == pid) break;
      if (std::chrono::steady_clock::now() - t0 > limit) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        ADD_FAILURE() << "plcrt run did not end within " << limit.count() << " s";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    stdout_text = slurp(out);
    stderr_text = slurp(err);
  }
  // Waits until stderr or stdout contains `what` (at most `limit`).
  bool wait_for_output(const std::string& what, std::chrono::seconds limit = std::chrono::seconds(30)) const {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < limit) {
      if (slurp(err).find(what) != std::string::npos || slurp(out).find(what) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
};

inline Proc start(const std::vector<std::string>& args) {
  static int n = 0;
  Proc p;
  ++n;
  p.out = tmpdir() / ("out" + std::to_string(n) + ".txt");
  p.err = tmpdir() / ("err" + std::to_string(n) + ".txt");
  p.pid = fork();
  if (p.pid == 0) {
    std::vector<char*> argv;
    std::string exe = PLCRT_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    FILE* o = std::freopen(p.out.c_str(), "w", stdout);
    FILE* e = std::freopen(p.err.c_str(), "w", stderr);
    (void)o;
    (void)e;
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return p;
}

inline Proc run(const std::vector<std::string>& args, std::chrono::seconds limit = std::chrono::seconds(60)) {
  Proc p = start(args);
  p.wait(limit);
  return p;
}

}  // namespace plcrt_service
