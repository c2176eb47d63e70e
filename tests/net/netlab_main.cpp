// cellguard-netlab: the network lab from the command line (tests/net/README.md).
//   cellguard-netlab check   build the three-host lab of a cell and remove it again; exit 0, or
//                            1 with the reason (no root, iproute2/nftables missing, ...)
//   cellguard-netlab sweep   remove the namespaces of labs whose process is gone
#include <cstdio>
#include <cstring>
#include <string>

#include "netlab.hpp"

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "check";
  if (cmd == "sweep") {
    std::printf("removed %d stale lab namespaces\n", cellguard::net::sweep_stale_labs());
    return 0;
  }
  if (cmd != "check") {
    std::fprintf(stderr, "usage: cellguard-netlab check|sweep\n");
    return 2;
  }
  std::string error;
  const auto lab = cellguard::net::NetLab::create(cellguard::net::cell_hosts(), error);
  if (!lab) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  for (const auto& h : lab->hosts()) std::printf("%s %s %s\n", h.name.c_str(), h.address.c_str(), lab->ns_name(h.name).c_str());
  return 0;
}
