#include "relay.hpp"

#include <signal.h>

#include <cinttypes>
#include <cstdio>

#include "cellguard/config/config.hpp"
#include "cellguard/hil/dds_monitor.hpp"
#include "cellguard/link/participant.hpp"

namespace cellguard::hil::app {

int run_relay(const std::string& ctrl_cfg, const std::string& robot_cfg) {
  sigset_t sigs;
  sigemptyset(&sigs);
  for (const int s : {SIGINT, SIGTERM, SIGUSR1, SIGUSR2}) sigaddset(&sigs, s);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  const config::LoadResult c = config::load_file(ctrl_cfg);
  const config::LoadResult r = config::load_file(robot_cfg);
  for (const config::LoadResult* l : {&c, &r}) {
    for (const auto& e : l->errors) std::fprintf(stderr, "%s\n", e.format().c_str());
  }
  if (!c.ok() || !r.ok()) return 2;
  link::LinkParams cp = c.config->link;
  cp.dds_config.clear();       // CYCLONEDDS_URI (loopback) from the rig
  cp.security.role = "robot";  // towards the controller it publishes the robot state
  link::LinkParams rp = r.config->link;
  rp.dds_config.clear();
  rp.security.role = "controller";  // towards the robot it publishes the override
  if (cp.domain_id == rp.domain_id && cp.security.enabled) {
    std::fprintf(stderr, "cellguard-hil relay: both sides on domain %u: a secured relay needs two domains\n", cp.domain_id);
    return 2;
  }
  try {
    link::Participant ctrl(cp);
    link::Participant robot(rp);
    LinkRelay relay(ctrl, robot);
    std::printf("{\"event\": \"ready\", \"ctrl_domain\": %u, \"robot_domain\": %u}\n", cp.domain_id, rp.domain_id);
    std::fflush(stdout);
    while (true) {
      const int s = sigwaitinfo(&sigs, nullptr);
      if (s == SIGINT || s == SIGTERM) break;
      if (s == SIGUSR1 || s == SIGUSR2) {
        relay.drop_robot_state(s == SIGUSR1);
        std::printf("{\"event\": \"drop\", \"on\": %s, \"last_forward_ns\": %" PRId64 "}\n", s == SIGUSR1 ? "true" : "false",
                    relay.last_state_forwarded_ns());
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellguard-hil relay: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace cellguard::hil::app
