// The `assistopt` command line: each module adds its subcommands through one
// registration function, so main.cc never changes when a module grows.
#pragma once

namespace CLI {
class App;
}

namespace assistopt::experiments {

using CommandAdder = void (*)(CLI::App& app);

// Called from a static initialiser in each *_cli.cc; returns true.
bool RegisterCommands(const char* module, CommandAdder adder);

}  // namespace assistopt::experiments
