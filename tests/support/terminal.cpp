// Pseudo-terminal runs of `lode`; see terminal.hpp. posix_openpt rather than forkpty: no libutil.
#include "terminal.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <stdexcept>

namespace lode::test {

TerminalRun run_lode_on_terminal(const std::vector<std::string>& args,
                                 const std::function<int(const std::string& output)>& watch, double timeout_s) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) throw std::runtime_error("no pseudo-terminal");
  const std::string slave_name = ::ptsname(master);
  // Built before fork: the child of a threaded process may not allocate before exec.
  std::vector<std::string> copy = args;
  std::string exe = LODE_BINARY;
  std::vector<char*> argv{exe.data()};
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::setsid();  // a session of its own, so the terminal becomes its controlling terminal
    const int slave = ::open(slave_name.c_str(), O_RDWR);
    if (slave < 0) ::_exit(127);
    ::dup2(slave, STDIN_FILENO);
    ::dup2(slave, STDOUT_FILENO);
    ::dup2(slave, STDERR_FILENO);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  TerminalRun r;
  Clock::time_point signalled{};
  bool sent = false, ended = false;
  int status = 0;
  auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  for (;;) {
    pollfd p{master, POLLIN, 0};
    ::poll(&p, 1, 5);
    char buf[4096];
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) {
      r.output.append(buf, static_cast<std::size_t>(n));
      if (watch && !sent && !ended)
        if (const int sig = watch(r.output)) {
          ::kill(pid, sig);
          signalled = Clock::now();
          r.signal_at_s = seconds(signalled - start);
          sent = true;
        }
      continue;  // drain what is there before looking at the process
    }
    if (!ended && ::waitpid(pid, &status, WNOHANG) == pid) {
      ended = true;
      if (sent) r.signal_to_exit_s = seconds(Clock::now() - signalled);
      continue;  // one more pass: read what it wrote last
    }
    // EIO once the terminal's last writer is gone (EAGAIN: nothing more for now).
    if (ended && (n == 0 || errno != EAGAIN || seconds(Clock::now() - start) > timeout_s + 5)) break;
    if (!ended && seconds(Clock::now() - start) > timeout_s) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ended = true;
    }
  }
  ::close(master);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

}  // namespace lode::test
