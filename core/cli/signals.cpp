#include "signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

#include "hexframe/io/atomic_file.h"

namespace hexframe::cli {

namespace {

std::atomic<bool> g_committing{false};
std::atomic<int> g_late_signal{0};
std::string g_phase = "starting";

extern "C" void on_interrupt(int sig) {
  if (g_committing.load()) {
    g_late_signal.store(sig);
    return;
  }
  remove_pending_temporaries();
  const char msg[] = "hexframe: interrupted; nothing written\n";
  ssize_t ignored = ::write(STDERR_FILENO, msg, sizeof msg - 1);
  (void)ignored;
  _exit(kExitInterrupted);
}

}  // namespace

void install_signal_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  // the three stop signals exclude each other: one handler runs at a time
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sigaddset(&sa.sa_mask, SIGHUP);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // SIGHUP ignored at start means nohup: it stays ignored. (SIGINT is
  // caught even when inherited ignored, as a shell does for background
  // jobs, so that kill -INT of a background run stops it cleanly.)
  struct sigaction old;
  if (sigaction(SIGHUP, nullptr, &old) == 0 && old.sa_handler != SIG_IGN) sigaction(SIGHUP, &sa, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

void set_phase(const std::string& what) { g_phase = what; }
const std::string& phase() { return g_phase; }
void begin_commit() { g_committing.store(true); }
int late_signal() { return g_late_signal.load(); }

}  // namespace hexframe::cli
