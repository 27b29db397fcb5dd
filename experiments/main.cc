// assistopt: reproduce tables, run ablations and sweeps, drive the robot.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include "experiments/cli.h"

namespace assistopt::experiments {
namespace {
std::map<std::string, CommandAdder>& Registry() {
  static std::map<std::string, CommandAdder> registry;
  return registry;
}
}  // namespace

bool RegisterCommands(const char* module, CommandAdder adder) {
  Registry()[module] = adder;
  return true;
}

}  // namespace assistopt::experiments

int main(int argc, char** argv) {
  CLI::App app{
      "assistopt: learning from interruptive direct teaching, with pluggable control optimisers"};
  app.require_subcommand(1);
  for (const auto& [name, adder] : assistopt::experiments::Registry()) adder(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "assistopt: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
