// How the hexframe command reacts to signals and to running out of memory,
// the part of docs/RELIABILITY.md's contract that lives in the process.
//
// install_signal_handlers(), called once at start:
// - SIGINT, SIGTERM, SIGHUP: until the outputs are committed, the handler
//   removes every temporary file (io/atomic_file.h, async-signal-safe),
//   prints "interrupted; nothing written" and exits 130 at once, from any
//   phase (reading, optimizing, writing). From begin_commit() on it only
//   notes the signal: the outputs are being renamed into place and the run
//   ends with its own exit code, saying the interrupt came too late.
//   SIGHUP inherited ignored (nohup) stays ignored.
// - SIGXFSZ (ulimit -f) is ignored, so that a write beyond the limit fails
//   with EFBIG and is reported and cleaned up like a full disk (exit 2).
//
// set_phase(what) names what the run is doing ("reading in.msh"), for the
// out-of-memory message "out of memory while reading in.msh" (exit 4).
#pragma once

#include <string>

namespace hexframe::cli {

inline constexpr int kExitInterrupted = 130;
inline constexpr int kExitOutOfMemory = 4;

void install_signal_handlers();
void set_phase(const std::string& what);
const std::string& phase();
// From here on a signal no longer stops the run (the outputs are complete).
void begin_commit();
// The signal noted after begin_commit(), 0 if none.
int late_signal();

}  // namespace hexframe::cli
