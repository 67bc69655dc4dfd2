#include "io/input_guard.hpp"

#include <cstring>

namespace declash::io {

InputGuardState& input_guard_state() {
  static InputGuardState state;
  return state;
}

ParsingInput::ParsingInput(const std::string& path, bool /*opening*/) {
  InputGuardState& s = input_guard_state();
  s.parsing_path.store(path.c_str());
  if (const FaultHook fault = s.parsing_fault.load()) fault();
}

ParsingInput::~ParsingInput() { input_guard_state().parsing_path.store(nullptr); }

void register_temporary_output(const std::string& path) {
  InputGuardState& s = input_guard_state();
  s.has_temporary.store(false);
  const std::size_t n = std::min(path.size(), sizeof(s.temporary) - 1);
  std::memcpy(s.temporary, path.data(), n);
  s.temporary[n] = '\0';
  s.has_temporary.store(true);
}

void unregister_temporary_output() { input_guard_state().has_temporary.store(false); }

}  // namespace declash::io

#include <hdf5.h>

namespace declash::io {

void prepare_hdf5_library() { H5dont_atexit(); }

}  // namespace declash::io
