// Helpers for the client tests: temporary folders, running the project's
// binaries as child processes (with a timeout), dpnav-server processes on
// loopback, and in-process servers. Header-only (each test is its own
// executable). Not thread-safe: call from the test's main thread.
#ifndef DPNAV_TESTS_CLIENT_CLIENT_TEST_UTIL_H_
#define DPNAV_TESTS_CLIENT_CLIENT_TEST_UTIL_H_

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/io/scenario.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "server/server.h"
#include "testing/test_support.h"

namespace dpnav::testing {

inline std::string ServerBinary() { return BinaryPath("server/dpnav-server"); }
inline std::string CliBinary() { return BinaryPath("client/cli/dpnav"); }
inline std::string LoadtestBinary() { return BinaryPath("client/loadtest/dpnav-loadtest"); }

inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
inline void WriteWholeFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}
// The lines of a command's output (its newlines).
inline int CountLines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// A fresh folder under $TEST_TMPDIR or /tmp, removed with the object.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TEST_TMPDIR");
    std::string tmpl = absl::StrCat(base ? base : "/tmp", "/dpnav-client-test-XXXXXX");
    char* made = ::mkdtemp(tmpl.data());
    path_ = made ? made : "";
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Starts `argv` with stdout and stderr redirected to files (empty: inherit).
inline pid_t Spawn(const std::vector<std::string>& argv, const std::string& out_path,
                   const std::string& err_path) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    if (!out_path.empty()) {
      int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::close(fd);
    }
    if (!err_path.empty()) {
      int fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

// Waits for `pid` up to `timeout`; kills it (SIGKILL) when it overruns.
// Returns the exit code, 128 + signal when killed by one, or -1 on timeout.
inline int WaitFor(pid_t pid, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return -2;
    if (std::chrono::steady_clock::now() > end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -3;
}

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs a binary to completion (bounded by `timeout`), capturing its output.
inline CommandResult RunCommand(const std::vector<std::string>& argv,
                                std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  TempDir dir;
  CommandResult result;
  pid_t pid = Spawn(argv, dir.File("out"), dir.File("err"));
  result.exit_code = WaitFor(pid, timeout);
  result.out = ReadWholeFile(dir.File("out"));
  result.err = ReadWholeFile(dir.File("err"));
  return result;
}

// A .scen file's queries as written (world coordinates for .json worlds),
// through core's scenario parser; a parse error fails the calling test.
inline std::vector<ScenarioQuery> ReadScenarioQueries(const std::string& path) {
  auto queries = ReadScenarioFile(path);
  EXPECT_TRUE(queries.ok()) << queries.status();
  return queries.ok() ? *std::move(queries) : std::vector<ScenarioQuery>{};
}

inline ClientOptions TargetOptions(const std::string& target) {
  ClientOptions options;
  options.target = target;
  return options;
}

// A client for tests that restart the server under load: 30 s deadlines and
// wait_for_ready, so calls sent while no server listens wait for the next.
inline ClientOptions RestartTolerantOptions(const std::string& target) {
  ClientOptions options = TargetOptions(target);
  options.default_deadline = absl::Seconds(30);
  options.wait_for_ready = true;
  return options;
}

// Starts an in-process dpnav server with `options` on 127.0.0.1:`port` (0:
// a free one), with 2 workers unless `options` sets them. A failure fails
// the calling test and returns null.
inline std::unique_ptr<server::Server> StartLoopbackServer(server::ServerOptions options = {},
                                                           int port = 0) {
  options.listen = "127.0.0.1";
  options.port = port;
  if (options.workers == 0) options.workers = 2;
  auto server = std::make_unique<server::Server>(std::move(options));
  const absl::Status s = server->Start();
  EXPECT_TRUE(s.ok()) << s;
  return s.ok() ? std::move(server) : nullptr;
}

// Polls grpc.health.v1 until SERVING (or `timeout`).
inline bool WaitServing(const std::string& target, std::chrono::milliseconds timeout) {
  ClientOptions options;
  options.target = target;
  options.default_deadline = absl::Milliseconds(500);
  auto client = Client::Create(options);
  if (!client.ok()) return false;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    auto health = (*client)->CheckHealth();
    if (health.ok() && *health == HealthStatus::kServing) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// A dpnav-server child process on 127.0.0.1 with a free port.
class ServerProcess {
 public:
  // Extra flags after --port PORT (0: a free one) --port-file ...; waits
  // until SERVING.
  static std::unique_ptr<ServerProcess> Start(const std::vector<std::string>& flags, int port = 0) {
    auto server = std::unique_ptr<ServerProcess>(new ServerProcess());
    const std::string port_file = server->dir_.File("port");
    std::vector<std::string> argv = {
        ServerBinary(), "--port", absl::StrCat(port), "--port-file", port_file, "--workers", "2"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    server->pid_ = Spawn(argv, "", server->dir_.File("log"));
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < end) {
      std::string text = ReadWholeFile(port_file);
      if (!text.empty() && text.back() == '\n') {
        server->port_ = std::atoi(text.c_str());
        break;
      }
      int status = 0;
      if (::waitpid(server->pid_, &status, WNOHANG) == server->pid_) {
        server->pid_ = -1;
        return nullptr;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (server->port_ <= 0) return nullptr;
    if (!WaitServing(server->address(), std::chrono::seconds(30))) return nullptr;
    return server;
  }

  ~ServerProcess() { Kill(); }

  int port() const { return port_; }
  std::string address() const { return absl::StrCat("127.0.0.1:", port_); }
  bool running() const { return pid_ > 0; }

  // kill -9, and reap.
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  // SIGTERM, and wait for the graceful exit; returns the exit code.
  int Terminate(std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGTERM);
    int code = WaitFor(pid_, timeout);
    pid_ = -1;
    return code;
  }

 private:
  ServerProcess() = default;
  TempDir dir_;
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_CLIENT_CLIENT_TEST_UTIL_H_
