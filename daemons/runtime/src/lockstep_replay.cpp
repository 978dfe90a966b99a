// Deterministic lockstep replay: the input LCM event log is read here (sextant::io's reader,
// bounded by the file size) and every event is dispatched in file order; publications go to
// the output log stamped with log time.
#include <sys/stat.h>

#include <cstdio>

#include "daemon_impl.hpp"

namespace sextant::runtime {
namespace {
// True when both paths name the same existing file (symbolic links and hard links resolved:
// same device and inode).
bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {};
  struct stat sb {};
  return stat(a.c_str(), &sa) == 0 && stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}
}  // namespace

std::string Daemon::Impl::open_replay() {
  const RuntimeConfig& rt = daemon.rt_;
  if (std::string err = replay_in.open(rt.replay_in); !err.empty()) {
    if (err.rfind(rt.replay_in + ": ", 0) == 0) err.erase(0, rt.replay_in.size() + 2);
    return "parameter 'replay_in': cannot open LCM log '" + rt.replay_in + "': " + err;
  }
  if (!rt.replay_out.empty()) {
    if (same_file(rt.replay_in, rt.replay_out)) {
      replay_in.close();
      return "parameter 'replay_out': '" + rt.replay_out + "' is the input log 'replay_in' ('" +
             rt.replay_in + "'); writing it would destroy the input";
    }
    replay_out = std::make_unique<lcm::LogFile>(rt.replay_out, "w");
    if (!replay_out->good()) {
      replay_out.reset();
      return "parameter 'replay_out': cannot create LCM log '" + rt.replay_out + "'";
    }
  }
  // Read the first event now, so that log time is defined before the loop (publications made
  // before it, e.g. an initial map, are stamped with the first event's time).
  read_next_event();
  if (has_pending) log_start = log_now = pending.timestamp;
  return {};
}

void Daemon::Impl::read_next_event() {
  for (;;) {
    switch (replay_in.next(pending)) {
      case sextant::io::LcmLogStatus::kEvent:
        has_pending = true;
        return;
      case sextant::io::LcmLogStatus::kEnd:
        has_pending = false;
        return;
      case sextant::io::LcmLogStatus::kCorrupt:
        // Reported, then skipped: the reader resynchronises on the next sync word. The run
        // ends with exit code 1 and the first such message.
        replay_truncated = true;
        set_error("replay_in: %s", replay_in.error().c_str());
        if (exit_message.empty()) exit_message = last_error;
        break;
    }
  }
}

bool Daemon::Impl::replay_step() {
  if (!has_pending) return false;
  log_now = pending.timestamp;
  run_due_timers(log_now);
  if (daemon.rt_.replay_passthrough && replay_out) {
    // Copied as read, before the outputs it causes: the next daemon sees the same order.
    passthrough.eventnum = out_events;
    passthrough.timestamp = pending.timestamp;
    passthrough.channel = pending.channel;  // grows to the longest channel name once
    passthrough.datalen = static_cast<std::int32_t>(pending.data.size());
    passthrough.data = pending.data.data();
    if (replay_out->writeEvent(&passthrough) == 0) ++out_events;
  }
  // Literal channel match (channel parameters only hold regex-neutral characters, so this is
  // what LCM's anchored regex subscription would match too).
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    Input& in = *inputs[i];
    if (in.channel == pending.channel)
      dispatch(in, pending.data.data(), static_cast<int>(pending.data.size()), pending.timestamp);
  }
  read_next_event();
  return has_pending;
}

bool Daemon::Impl::write_replay(Output& out, std::size_t size) {
  if (!replay_out) return true;  // no output log: publications are counted, then discarded
  out.event.eventnum = out_events;
  out.event.timestamp = log_now;  // never the wall clock
  out.event.datalen = static_cast<std::int32_t>(size);
  out.event.data = out.buffer.data();
  if (replay_out->writeEvent(&out.event) != 0) return false;
  ++out_events;
  return true;
}

void Daemon::Impl::close_replay() {
  replay_out.reset();  // closes (flushes) the output log
  has_pending = false;
  replay_in.close();
}

}  // namespace sextant::runtime
