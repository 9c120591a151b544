// Running the `lode` binary on a pseudo-terminal, as a user at a terminal would: what it draws
// there only when stderr is a terminal (the progress line) can be seen and tested.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace lode::test {

struct TerminalRun {
  int exit_code = -1;   ///< or 128 + the signal that ended it
  std::string output;   ///< everything written to the terminal (stdout and stderr), as written
  /// Seconds from the signal watch() asked for to the process's end (-1: none was sent).
  double signal_to_exit_s = -1;
  /// Seconds from the start to the signal (-1: none was sent).
  double signal_at_s = -1;
};

/// Runs the built `lode` with `args`, its stdin, stdout and stderr a new pseudo-terminal.
/// `watch`, when given, sees the whole output so far each time more arrives and may return a
/// signal to send the process (once; 0: none yet). A run past `timeout_s` is killed (SIGKILL)
/// and reported as 128 + 9.
TerminalRun run_lode_on_terminal(const std::vector<std::string>& args,
                                 const std::function<int(const std::string& output)>& watch = {},
                                 double timeout_s = 120);

}  // namespace lode::test
