// The daemon's life cycle (server/daemon.h) without the clasp-server binary: run_daemon in a
// forked child on a loopback domain of this run's own prints its one ready line, serves, and
// exits 0 on SIGTERM; a config whose model is missing fails before anything starts.
#include "server/daemon.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "client/client.h"
#include "common/error.h"
#include "tests/server/dds_domain.h"

namespace clasp::server {
namespace {

ServerConfig daemon_config(int domain) {
  ServerConfig c;
  c.server_id = "daemon-test";
  c.model = std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model";
  c.dds.domain = domain;  // profile "" = the built-in loopback recipe
  c.log_level = "warn";
  return c;
}

// The first line `fd` carries within `timeout_s`, "" if none.
std::string read_line(int fd, double timeout_s) {
  std::string got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until && got.find('\n') == std::string::npos) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[256];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    got.append(buf, static_cast<size_t>(n));
  }
  const auto eol = got.find('\n');
  return eol == std::string::npos ? "" : got.substr(0, eol);
}

TEST(Daemon, PrintsReadyServesAndStopsCleanlyOnSigterm) {
  const int domain = clasp::testing::unique_domain(50);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the daemon: stdout on the pipe, as clasp-server's main runs it
    ::dup2(fds[1], 1);
    ::close(fds[0]);
    int rc = 3;
    try {
      rc = run_daemon(daemon_config(domain));
    } catch (const Error&) {
      rc = 2;
    }
    std::fflush(stdout);
    ::_exit(rc);
  }
  ::close(fds[1]);
  const std::string ready = read_line(fds[0], 30);
  ::close(fds[0]);
  EXPECT_EQ(ready.rfind("clasp-server ready id=daemon-test domain=" + std::to_string(domain) + " shard=0/1 size=0", 0),
            0u)
      << ready;
  if (!ready.empty()) {
    client::ClientOptions o;
    o.domain = domain;
    client::Client c(o);
    ASSERT_TRUE(c.wait_for_servers(1, 15));
    const auto st = c.status();
    ASSERT_EQ(st.size(), 1u);
    EXPECT_EQ(st[0].status.server_id, "daemon-test");
    EXPECT_EQ(st[0].status.index_size, 0u);
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the daemon died of signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(Daemon, AMissingModelFailsBeforeServing) {
  sigset_t saved;
  pthread_sigmask(SIG_SETMASK, nullptr, &saved);
  ServerConfig c = daemon_config(clasp::testing::unique_domain(51));
  c.model = "/nonexistent/clasp.model";
  try {
    run_daemon(c);
    ADD_FAILURE() << "run_daemon served without a model";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNotFound);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/clasp.model"), std::string::npos) << e.what();
  }
  pthread_sigmask(SIG_SETMASK, &saved, nullptr);  // run_daemon blocked SIGINT/SIGTERM here
}

}  // namespace
}  // namespace clasp::server
