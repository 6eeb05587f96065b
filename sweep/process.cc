#include "sweep/process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <thread>

namespace skein::sweep {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Waits up to `ms` for the child to end; true when it has (then reaped into *status).
bool wait_for(pid_t pid, int pidfd, int ms, int* status) {
  if (pidfd >= 0) {
    pollfd p{pidfd, POLLIN, 0};
    const int r = ::poll(&p, 1, ms);
    if (r == 0) return false;
    // r > 0: exited; r < 0 (EINTR): fall through to a non-blocking check
  } else {
    // no pidfd (a kernel before 5.3): check every 2 ms
    const auto t0 = Clock::now();
    while (since(t0) * 1e3 < ms) {
      if (::waitpid(pid, status, WNOHANG) == pid) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  return ::waitpid(pid, status, WNOHANG) == pid;
}

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, const std::filesystem::path& log,
                          double timeout_s, const std::atomic<bool>* stop) {
  ProcessResult r;
  if (argv.empty()) {
    r.error = "no command";
    return r;
  }
  // everything the child needs is prepared before fork: after it only async-signal-safe calls
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    r.error = "cannot create " + log.string() + ": " + std::strerror(errno);
    return r;
  }
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    r.error = std::string("fork: ") + std::strerror(errno);
    ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    return r;
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(126);  // the sweep died between fork and prctl
    if (null_fd >= 0) ::dup2(null_fd, 0);
    ::dup2(log_fd, 1);
    ::dup2(log_fd, 2);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent: no race with a kill before the child's setpgid
  ::close(log_fd);
  if (null_fd >= 0) ::close(null_fd);
  const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));

  int status = 0;
  bool done = false, timed_out = false, interrupted = false;
  double term_sent_at = -1.0;
  while (!done) {
    int ms = 100;  // the stop flag is looked at this often
    if (timeout_s > 0 && !timed_out) {
      const double left = timeout_s - since(t0);
      if (left <= 0) {
        ::kill(-pid, SIGKILL);
        timed_out = true;
      } else {
        ms = std::min(ms, static_cast<int>(left * 1e3) + 1);
      }
    }
    if (stop != nullptr && stop->load() && !interrupted) {
      ::kill(-pid, SIGTERM);
      interrupted = true;
      term_sent_at = since(t0);
    }
    if (interrupted && since(t0) - term_sent_at > 2.0) ::kill(-pid, SIGKILL);
    done = wait_for(pid, pidfd, ms, &status);
  }
  if (pidfd >= 0) ::close(pidfd);
  r.wall_s = since(t0);
  if (timed_out) {
    r.end = ProcessResult::End::timed_out;
  } else if (interrupted) {
    r.end = ProcessResult::End::interrupted;
  } else if (WIFEXITED(status)) {
    r.end = ProcessResult::End::exited;
    r.code = WEXITSTATUS(status);
  } else {
    r.end = ProcessResult::End::signalled;
    r.code = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }
  return r;
}

std::string tail_lines(const std::filesystem::path& file, int max_lines) {
  std::ifstream in(file);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > max_lines) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}

}  // namespace skein::sweep
