// Deterministic lockstep replay: the input LCM event log is read here and every event is
// dispatched in file order; publications go to the output log stamped with log time.
#include <sys/stat.h>

#include <cstdio>

#include "daemon_impl.hpp"

namespace sextant::runtime {
namespace {
long file_size(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : -1;
}
}  // namespace

std::string Daemon::Impl::open_replay() {
  const RuntimeConfig& rt = daemon.rt_;
  input_size = file_size(rt.replay_in);
  replay_in = std::make_unique<lcm::LogFile>(rt.replay_in, "r");
  if (input_size < 0 || !replay_in->good()) {
    replay_in.reset();
    return "parameter 'replay_in': cannot open LCM log '" + rt.replay_in + "'";
  }
  if (!rt.replay_out.empty()) {
    replay_out = std::make_unique<lcm::LogFile>(rt.replay_out, "w");
    if (!replay_out->good()) {
      replay_out.reset();
      return "parameter 'replay_out': cannot create LCM log '" + rt.replay_out + "'";
    }
  }
  // Read the first event now, so that log time is defined before the loop (publications made
  // before it, e.g. an initial map, are stamped with the first event's time).
  pending = replay_in->readNextEvent();
  pending_end = std::ftell(replay_in->getFilePtr());
  if (pending != nullptr) {
    log_start = log_now = pending->timestamp;
  } else if (input_size > 0) {
    replay_truncated = true;
    set_error("replay_in: '%s' holds no complete LCM event", rt.replay_in.c_str());
    exit_message = last_error;
  }
  return {};
}

bool Daemon::Impl::replay_step() {
  if (pending == nullptr) return false;
  log_now = pending->timestamp;
  run_due_timers(log_now);
  if (daemon.rt_.replay_passthrough && replay_out) {
    // Copied as read, before the outputs it causes: the next daemon sees the same order.
    passthrough.eventnum = out_events;
    passthrough.timestamp = pending->timestamp;
    passthrough.channel = pending->channel;  // grows to the longest channel name once
    passthrough.datalen = pending->datalen;
    passthrough.data = pending->data;
    if (replay_out->writeEvent(&passthrough) == 0) ++out_events;
  }
  // Literal channel match (channel parameters only hold regex-neutral characters, so this is
  // what LCM's anchored regex subscription would match too).
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    Input& in = *inputs[i];
    if (in.channel == pending->channel)
      dispatch(in, pending->data, static_cast<int>(pending->datalen), pending->timestamp);
  }
  good_end = pending_end;
  pending = replay_in->readNextEvent();
  pending_end = std::ftell(replay_in->getFilePtr());
  if (pending == nullptr && good_end < input_size) {
    // lcm_eventlog skips garbage up to the next sync word, so bytes left after the last
    // complete event are a truncated or corrupt tail.
    replay_truncated = true;
    set_error("replay_in: '%s': truncated or corrupt event after byte %ld of %ld",
              daemon.rt_.replay_in.c_str(), good_end, input_size);
    exit_message = last_error;
  }
  return pending != nullptr;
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
  pending = nullptr;
  replay_in.reset();
}

}  // namespace sextant::runtime
