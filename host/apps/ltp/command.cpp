#include "ltp/command.hpp"

#include <algorithm>

namespace ltp::cli {
namespace {

// Function-local static: registration from other translation units' static initialisers is
// safe whatever their order.
std::vector<Command>& registry() {
  static std::vector<Command> all;
  return all;
}

}  // namespace

Registration::Registration(std::string_view name, std::string_view summary, CommandFn run) {
  registry().push_back(Command{name, summary, run});
}

std::vector<Command> commands() {
  std::vector<Command> sorted = registry();
  std::sort(sorted.begin(), sorted.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  return sorted;
}

}  // namespace ltp::cli
