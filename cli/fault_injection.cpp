#include "cli/fault_injection.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "engine/pipeline/shard_context.hpp"
#include "io/input_guard.hpp"

namespace declash::cli {
namespace {

enum class Fault { none, segv, bus, fpe, ill, abort, hang, oom };

Fault g_fault = Fault::none;
std::int64_t g_shard_frame = -1;       // -in-shard: the frame whose shard faults; -1: the first shard
std::atomic<bool> g_shard_done{false};  // the first-shard case fires once
std::int64_t g_span = 1;               // -in-hdf5: which parsing span faults
std::atomic<std::int64_t> g_spans_seen{0};

Fault parse_fault(const std::string& name) {
  if (name == "segv") return Fault::segv;
  if (name == "bus") return Fault::bus;
  if (name == "fpe") return Fault::fpe;
  if (name == "ill") return Fault::ill;
  if (name == "abort") return Fault::abort;
  if (name == "hang") return Fault::hang;
  if (name == "oom") return Fault::oom;
  return Fault::none;
}

void fire() {
  switch (g_fault) {
    case Fault::none: return;
    case Fault::segv: std::raise(SIGSEGV); return;
    case Fault::bus: std::raise(SIGBUS); return;
    case Fault::fpe: std::raise(SIGFPE); return;
    case Fault::ill: std::raise(SIGILL); return;
    case Fault::abort: std::abort();
    case Fault::hang:
      for (;;) ::pause();
    case Fault::oom: {
      // address space only (never touched), kept so that nothing is returned before the refusal
      static std::vector<void*> held;
      for (;;) {
        void* block = std::malloc(std::size_t{64} << 20);
        if (block == nullptr) throw std::bad_alloc();
        held.push_back(block);
      }
    }
  }
}

void fault_in_shard(std::int64_t begin, std::int64_t count) {
  const bool chosen = g_shard_frame < 0 ? !g_shard_done.exchange(true)
                                        : begin <= g_shard_frame && g_shard_frame < begin + count;
  if (chosen) fire();
}

void fault_in_hdf5() {
  if (g_spans_seen.fetch_add(1) + 1 == g_span) fire();
}

}  // namespace

void install_fault_injection() {
  const char* value = std::getenv("DECLASH_FAULT_INJECT");
  if (value == nullptr) return;
  const std::string text(value);
  const std::size_t dash = text.find("-in-");
  if (dash == std::string::npos) return;
  g_fault = parse_fault(text.substr(0, dash));
  if (g_fault == Fault::none) return;
  std::string place = text.substr(dash + 4);
  std::int64_t argument = -1;
  if (const std::size_t colon = place.find(':'); colon != std::string::npos) {
    argument = std::strtoll(place.c_str() + colon + 1, nullptr, 10);
    place.resize(colon);
  }
  if (place == "shard") {
    g_shard_frame = argument;
    engine::shard_fault_hook.store(fault_in_shard);
  } else if (place == "hdf5") {
    g_span = argument > 0 ? argument : 1;
    io::input_guard_state().parsing_fault.store(fault_in_hdf5);
  } else if (place == "preflight") {
    io::input_guard_state().preflight_fault.store(fire);
  }
}

}  // namespace declash::cli
