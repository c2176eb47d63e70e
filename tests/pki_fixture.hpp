#pragma once
// Test PKIs (SR-13): made with the project's own toolchain/make-pki.sh (CELLGUARD_MAKE_PKI, a
// compile definition of the tests that include this), and the shell commands that damage them.
#include <sys/wait.h>

#include <cstdlib>
#include <string>

namespace cellguard::test {

/// Runs a shell command quietly; its exit status (-1 when it did not exit).
inline int run_quiet(const std::string& cmd) {
  const int rc = std::system(("(" + cmd + ") >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// make-pki.sh DIR ARGS; its exit status.
inline int make_pki(const std::string& dir, const std::string& args = "") {
  return run_quiet(std::string(CELLGUARD_MAKE_PKI) + " " + dir + " " + args);
}

}  // namespace cellguard::test
