#include "cellguard/command.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>

namespace cellguard::app {

namespace {
constexpr std::size_t kMaxCommands = 32;
std::array<Command, kMaxCommands>& table() {
  static std::array<Command, kMaxCommands> t{};
  return t;
}
std::size_t& count() {
  static std::size_t n = 0;
  return n;
}
}  // namespace

Registrar::Registrar(const Command& c) {
  if (count() >= kMaxCommands) {
    std::fputs("cellguard: too many subcommands registered\n", stderr);
    std::abort();
  }
  table()[count()++] = c;
}

std::span<const Command> commands() { return {table().data(), count()}; }

}  // namespace cellguard::app
