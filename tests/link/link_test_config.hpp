#pragma once
// A cell YAML for the link tests: loopback DDS, a partition of its own (other test runs on this
// machine stay apart), sensors off, and the override timing under test.
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "child_process.hpp"

namespace cellguard::test {

struct LinkTestConfig {
  std::string path;
  std::string partition;
  std::string trajectory;
};

/// pki_dir: the cell's PKI (make-pki.sh) for a secured link; "" = plain DDS (a lab cell).
inline LinkTestConfig write_link_config(const std::string& tag, int deadline_ms = 20, int lease_ms = 50,
                                        int holdoff_ms = 100, const std::string& naming = "cellguard",
                                        const std::string& pki_dir = "", const std::string& crypto = "sign") {
  static std::atomic<int> counter{0};
  const std::string id = tag + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("cellguard-link-" + id);
  std::filesystem::create_directories(dir);
  LinkTestConfig c;
  c.path = (dir / "cell.yaml").string();
  c.partition = "test-" + id;
  c.trajectory = (dir / "trajectory.csv").string();
  std::ofstream f(c.path);
  f << "cell: {name: link-test}\n"
    << "loop: {realtime_mode: permissive}\n"
    << "camera: {enabled: false}\n"
    << "kinect: {enabled: false}\n"
    << "watchdog: {camera: {required: false}, kinect: {required: false}}\n"
    << "ssm: {t_r_s: 0.5}\n"
    << "link:\n"
    << "  partition: " << c.partition << "\n"
    << "  naming: " << naming << "\n"
    << "  dds_config: '" << loopback_dds_config() << "'\n"
    << "  override_deadline_ms: " << deadline_ms << "\n"
    << "  override_lease_ms: " << lease_ms << "\n";
  if (pki_dir.empty()) {
    f << "  security: {enabled: false}\n";
  } else {
    f << "  security:\n"
      << "    identity_ca: " << pki_dir << "/identity_ca.pem\n"
      << "    permissions_ca: " << pki_dir << "/permissions_ca.pem\n"
      << "    governance: " << pki_dir << (crypto == "encrypt" ? "/governance_encrypt.p7s" : "/governance.p7s") << "\n"
      << "    identity_certificate: " << pki_dir << "/{role}/identity.pem\n"
      << "    private_key: " << pki_dir << "/{role}/identity_key.pem\n"
      << "    permissions: " << pki_dir << "/{role}/permissions.p7s\n"
      << "    crypto: " << crypto << "\n";
  }
  f
    << "robot_interface:\n"
    << "  resume_holdoff_ms: " << holdoff_ms << "\n"
    << "  trajectory_file: " << c.trajectory << "\n";
  return c;
}

}  // namespace cellguard::test
