// Force-included by the fuzz preset (-include): nlohmann::json
// checks its preconditions with JSON_ASSERT, which is assert() and so off
// under NDEBUG. The one that matters most is operator[] on a const object
// with a key it does not have: undefined behaviour that ASan does not see (it
// reads inside the map's own node) and that crashed armtune serve. Here a
// failed check traps at once, so a fuzzer stops on it.
#pragma once
#define JSON_ASSERT(x) ((x) ? static_cast<void>(0) : __builtin_trap())
