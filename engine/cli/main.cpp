// `lode <command> [options]`: parses arguments, limits threads, runs one command and maps
// errors to exit codes (2 for bad input or usage, with the message on stderr).
#include <tbb/global_control.h>

#include <atomic>
#include <csignal>

#include <iostream>
#include <memory>
#include <optional>

#include "engine/cli/cli.hpp"
#include "lode/error.hpp"

namespace {

// Raised by SIGINT/SIGTERM; the pipelines poll it at their stage boundaries. A lock-free atomic
// store is async-signal-safe.
std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int) { g_interrupted.store(true, std::memory_order_relaxed); }

}  // namespace

int main(int argc, char** argv) {
  using namespace lode::cli;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  // SA_RESTART: the handler only raises the flag, so a read, write or wait it lands in must
  // carry on (a reader would otherwise see EINTR as an I/O error and exit 2, not 130).
  sa.sa_flags = SA_RESTART;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  CLI::App app{"Lode: keeps orebody wireframes up to date (local updating, snapping, clipping, implicit rebuild)",
               "lode"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lode 0.1.0");
  Common common;
  common.control.cancel = &g_interrupted;
  std::vector<Command> commands = {add_check(app, common), add_convert(app, common), add_generate(app, common), add_update(app, common),
                                   add_simplify(app, common), add_repair(app, common),
                                   add_snap(app, common), add_clip(app, common), add_loft(app, common),
                                   add_splice(app, common), add_batch(app, common),
                                   add_reconstruct(app, common), add_view(app, common),
                                   add_model(app, common), add_section(app, common)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  std::optional<tbb::global_control> limit;
  if (common.threads > 0)
    limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(common.threads));
  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      // A signal that comes after a command finished cleanly interrupted nothing (its outputs are
      // whole, written atomically): the run says 0, not 130. A failed run that was signalled
      // (a batch with cancelled jobs) says 130.
      // Every command's stages (and the kernels inside long ones) draw one progress line on a
      // terminal; `lode batch` and `lode section` draw their own.
      ProgressBar bar(common, c.app->get_name());
      if (bar.enabled()) common.bar = &bar, common.control.progress = bar.callback();
      const int code = c.run();
      return code != 0 && g_interrupted.load() ? kExitInterrupted : code;
    } catch (const lode::Cancelled& e) {
      std::cerr << "lode " << c.app->get_name() << ": interrupted; nothing was written\n";
      return kExitInterrupted;
    } catch (const lode::InvalidInput& e) {
      std::cerr << "lode " << c.app->get_name() << ": error: " << e.what() << '\n';
      return kExitBadInput;
    } catch (const lode::IoError& e) {
      std::cerr << "lode " << c.app->get_name() << ": error: " << e.what() << '\n';
      return kExitBadInput;
    } catch (const lode::ConstraintError& e) {
      std::cerr << "lode " << c.app->get_name() << ": error: " << e.what() << '\n';
      return kExitDefects;
    } catch (const std::bad_alloc&) {
      std::cerr << "lode " << c.app->get_name() << ": error: out of memory\n";
      return kExitInternal;
    } catch (const std::exception& e) {
      std::cerr << "lode " << c.app->get_name() << ": internal error: " << e.what() << '\n';
      return kExitInternal;
    }
  }
  return kExitBadInput;
}
