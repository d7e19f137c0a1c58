// Starts the real clasp-server binary as a child process for the e2e tests, waits for its
// "clasp-server ready" line, and stops it with SIGTERM (graceful) or SIGKILL (crash). After a
// kill the test run's teardown calls `fastdds shm clean` (gotcha G8).
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace clasp::testing {

class DaemonProcess {
 public:
  /// Runs `binary args...` with stdout on a pipe; stderr goes to `log_path`.
  DaemonProcess(const std::string& binary, const std::vector<std::string>& args, const std::string& log_path) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (log >= 0) ::dup2(log, 2);
      ::close(fds[0]);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(binary.c_str()));
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out_ = fds[0];
  }
  ~DaemonProcess() {
    if (pid_ > 0 && !exited_) kill9();
    if (out_ >= 0) ::close(out_);
  }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  /// Waits up to `timeout_s` for the ready line; returns it ("" on timeout or early exit).
  std::string wait_ready(double timeout_s = 20) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      const auto pos = buffer_.find('\n');
      if (pos != std::string::npos && buffer_.rfind("clasp-server ready", 0) == 0) return buffer_.substr(0, pos);
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, 100) > 0) {
        char buf[512];
        const ssize_t n = ::read(out_, buf, sizeof buf);
        if (n <= 0) return "";
        buffer_.append(buf, static_cast<size_t>(n));
      }
    }
    return "";
  }

  /// SIGTERM and wait; returns the exit status (or -signal).
  int terminate(double timeout_s = 20) {
    ::kill(pid_, SIGTERM);
    return wait(timeout_s);
  }
  /// SIGKILL and reap.
  void kill9() {
    ::kill(pid_, SIGKILL);
    wait(10);
  }
  bool alive() const { return !exited_ && ::kill(pid_, 0) == 0; }
  pid_t pid() const { return pid_; }

 private:
  int wait(double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      ::usleep(10000);
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    exited_ = true;
    return -1000;  // did not stop in time
  }

  pid_t pid_ = -1;
  int out_ = -1;
  bool exited_ = false;
  std::string buffer_;
};

/// Removes Fast DDS shared-memory segments of killed processes (only unused ones).
inline void shm_clean() { (void)std::system("fastdds shm clean >/dev/null 2>&1"); }

}  // namespace clasp::testing
