#include "cli/commands.h"

namespace armtune::cli {

namespace {
constexpr Command kCommands[] = {
    {"simulate", SetupSimulate, false},
    {"tune", SetupTune, true},
    {"verify", SetupVerify, false},
    {"compare", SetupCompare, true},
#ifdef ARMTUNE_HAVE_PAGMO
    {"pareto", SetupPareto, true},
#else
    {"pareto", nullptr, true, "this armtune was built without pagmo (rebuild with -DARMTUNE_WITH_PAGMO=ON)"},
#endif
    {"export", SetupExport, false},
    {"excite", SetupExcite, false},
    {"identify", SetupIdentify, false},
#ifdef ARMTUNE_HAVE_SERVE
    {"serve", SetupServe, false},
#else
    {"serve", nullptr, false, "this armtune was built without the web tuner (rebuild with -DARMTUNE_WITH_SERVE=ON and libcpp-httplib-dev)"},
#endif
};
}  // namespace

std::span<const Command> Commands() { return kCommands; }

const Command* FindCommand(const std::string& name) {
  for (const Command& c : kCommands)
    if (name == c.name) return &c;
  return nullptr;
}

}  // namespace armtune::cli
