// Test fixtures for the ROS 1 backend: child processes and a rosmaster on a free
// loopback port, both stopped by their destructors (also when a test fails). Every wait
// is bounded.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace assistopt::robot::ros1::testing {

inline double Seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// A TCP port on 127.0.0.1 that was free a moment ago.
inline int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

inline bool PortAccepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0;
  ::close(fd);
  return ok;
}

// A child process (stdout and stderr to `log`), SIGTERM then SIGKILL on destruction.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawn_file_actions_addclose(&fa, 0);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawnp(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Process() { Stop(); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  bool started() const { return pid_ > 0; }
  bool Running() {
    if (pid_ <= 0 || exited_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      status_ = status;
    }
    return !exited_;
  }
  // SIGKILL now (a crash, as far as ROS peers can tell), and reap.
  void Kill() {
    if (!Running()) return;
    ::kill(pid_, SIGKILL);
    WaitExit(5.0);
  }
  // SIGTERM, up to `timeout` s, then SIGKILL. Returns the exit status (waitpid form).
  int Stop(double timeout = 5.0) {
    if (Running()) {
      ::kill(pid_, SIGTERM);
      if (!WaitExit(timeout)) {
        ::kill(pid_, SIGKILL);
        WaitExit(5.0);
      }
    }
    return status_;
  }
  std::string Log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  bool WaitExit(double timeout) {
    const double t0 = Seconds();
    while (Running() && Seconds() - t0 < timeout)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return !Running();
  }
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string log_;
};

// A temp ROS_HOME, the loopback environment, and `rosmaster --core` on a free port.
class RosTestEnv {
 public:
  explicit RosTestEnv(bool start_master = true) {
    char tmpl[] = "/tmp/assistopt_ros_XXXXXX";
    dir_ = ::mkdtemp(tmpl) ? tmpl : "/tmp";
    port_ = FreePort();
    uri_ = "http://127.0.0.1:" + std::to_string(port_);
    ::setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");
    ::setenv("ROS_HOME", dir_.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (dir_ + "/log").c_str(), 1);
    if (!start_master) return;
    master_ = std::make_unique<Process>(
        std::vector<std::string>{ASSISTOPT_ROSMASTER, "--core", "-p", std::to_string(port_)},
        dir_ + "/master.log");
    const double t0 = Seconds();
    while (master_->Running() && !PortAccepts(port_) && Seconds() - t0 < 15)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    master_ready_ = master_->Running() && PortAccepts(port_);
    master_seconds_ = Seconds() - t0;
  }
  ~RosTestEnv() {
    sims_.clear();
    if (master_) master_->Stop();
    std::error_code ec;
    if (dir_ != "/tmp") std::filesystem::remove_all(dir_, ec);
  }

  bool master_ready() const { return master_ready_; }
  double master_seconds() const { return master_seconds_; }
  const std::string& uri() const { return uri_; }
  int port() const { return port_; }
  const std::string& dir() const { return dir_; }
  std::string MasterLog() const { return master_ ? master_->Log() : ""; }

  // Starts assistopt_pr2_sim with extra arguments; owned by the environment (stopped
  // before the master).
  Process& StartSim(const std::vector<std::string>& args = {}) {
    std::vector<std::string> argv = {ASSISTOPT_PR2_SIM, "--master-uri", uri_};
    argv.insert(argv.end(), args.begin(), args.end());
    sims_.push_back(
        std::make_unique<Process>(argv, dir_ + "/sim" + std::to_string(sims_.size()) + ".log"));
    return *sims_.back();
  }

 private:
  std::string dir_, uri_;
  int port_ = -1;
  bool master_ready_ = false;
  double master_seconds_ = 0;
  std::unique_ptr<Process> master_;
  std::vector<std::unique_ptr<Process>> sims_;
};

}  // namespace assistopt::robot::ros1::testing
