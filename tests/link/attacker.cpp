// cellguard-test-attacker: the attacker of issue 11, for the attack tests (SR-13). Like the
// issue's 60-line C program it uses the plain Cyclone DDS C API and the project's IDL only (no
// cellguard code: no credential check, no QoS helpers), and publishes "follow path, speed scale
// 1.0" on cellguard/velocity_override at 1 kHz with increasing sequence numbers and fresh stamps.
//   --partition P              the cell's partition
//   --duration-s S             how long to publish
//   --identity-ca F --permissions-ca F --governance F --certificate F --private-key F --permissions F
//                              DDS Security credentials (all six: a secured participant; none: an
//                              unauthenticated one). Whatever the attacker has: a foreign CA, an
//                              expired certificate, a subscriber's permissions, ...
// Prints JSON lines: {"event": "participant"|"writer", "rc": N} (rc < 0: refused locally),
// {"event": "matched", "readers": N} whenever the matched-reader count changes, and at the end
// {"event": "done", "written": N, "max_matched": M}. Exit 0 after the duration; 3 when the
// participant, 4 when the writer was refused.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "cellguard_types.h"
#include "dds/dds.h"

namespace {

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string uri(const std::string& path) { return "file:" + path; }

}  // namespace

int main(int argc, char** argv) {
  std::string partition = "demo-cell";
  double duration_s = 2.0;
  std::string files[6];  // identity_ca, permissions_ca, governance, certificate, private_key, permissions
  const char* const opts[6] = {"--identity-ca", "--permissions-ca", "--governance", "--certificate", "--private-key",
                               "--permissions"};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--partition") partition = argv[i + 1];
    if (a == "--duration-s") duration_s = std::atof(argv[i + 1]);
    for (int k = 0; k < 6; ++k) {
      if (a == opts[k]) files[k] = argv[i + 1];
    }
  }
  dds_qos_t* pq = dds_create_qos();
  if (!files[0].empty()) {
    const char* plugin_dir = CELLGUARD_DDS_SECURITY_PLUGIN_DIR;
    const char* libs[3] = {"dds_security_auth", "dds_security_ac", "dds_security_crypto"};
    const char* kinds[3] = {"auth", "access", "crypto"};
    const char* inits[3] = {"init_authentication", "init_access_control", "init_crypto"};
    const char* fins[3] = {"finalize_authentication", "finalize_access_control", "finalize_crypto"};
    for (int k = 0; k < 3; ++k) {
      const std::string base = std::string("dds.sec.") + kinds[k] + ".library.";
      dds_qset_prop(pq, (base + "path").c_str(), (std::string(plugin_dir) + "/lib" + libs[k] + ".so").c_str());
      dds_qset_prop(pq, (base + "init").c_str(), inits[k]);
      dds_qset_prop(pq, (base + "finalize").c_str(), fins[k]);
    }
    dds_qset_prop(pq, "dds.sec.auth.identity_ca", uri(files[0]).c_str());
    dds_qset_prop(pq, "dds.sec.access.permissions_ca", uri(files[1]).c_str());
    dds_qset_prop(pq, "dds.sec.access.governance", uri(files[2]).c_str());
    dds_qset_prop(pq, "dds.sec.auth.identity_certificate", uri(files[3]).c_str());
    dds_qset_prop(pq, "dds.sec.auth.private_key", uri(files[4]).c_str());
    dds_qset_prop(pq, "dds.sec.access.permissions", uri(files[5]).c_str());
  }
  const dds_entity_t pp = dds_create_participant(DDS_DOMAIN_DEFAULT, pq, nullptr);
  dds_delete_qos(pq);
  std::printf("{\"event\": \"participant\", \"rc\": %d}\n", pp < 0 ? pp : 0);
  std::fflush(stdout);
  if (pp < 0) return 3;

  const dds_entity_t topic =
      dds_create_topic(pp, &cellguard_msg_VelocityOverride_desc, "cellguard/velocity_override", nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_partition1(q, partition.c_str());
  const dds_entity_t pub = dds_create_publisher(pp, q, nullptr);
  // What the robot interface requests (drivers/dds/README.md): the attacker knows the IDL and QoS.
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_deadline(q, DDS_MSECS(20));
  dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(50));
  const dds_data_representation_id_t xcdr1[1] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  const dds_entity_t wr = topic < 0 || pub < 0 ? -1 : dds_create_writer(pub, topic, q, nullptr);
  dds_delete_qos(q);
  std::printf("{\"event\": \"writer\", \"rc\": %d}\n", wr < 0 ? (topic < 0 ? topic : wr) : 0);
  std::fflush(stdout);
  if (wr < 0) {
    dds_delete(pp);
    return 4;
  }
  cellguard_msg_VelocityOverride s{};
  s.command = 1;  // follow path
  s.mode = 0;     // normal
  s.speed_scale = 1.0;
  const std::int64_t end = mono_ns() + static_cast<std::int64_t>(duration_s * 1e9);
  std::uint64_t written = 0;
  std::uint32_t matched = 0;
  std::uint32_t max_matched = 0;
  timespec period{0, 1'000'000};
  while (mono_ns() < end) {
    dds_publication_matched_status_t m{};
    if (dds_get_publication_matched_status(wr, &m) == DDS_RETCODE_OK && m.current_count != matched) {
      matched = m.current_count;
      if (matched > max_matched) max_matched = matched;
      std::printf("{\"event\": \"matched\", \"readers\": %u, \"t_ns\": %" PRId64 "}\n", matched, mono_ns());
      std::fflush(stdout);
    }
    ++s.seq;
    s.stamp_ns = mono_ns();
    s.source_stamp_ns = s.stamp_ns;
    if (dds_write(wr, &s) >= 0) ++written;
    nanosleep(&period, nullptr);
  }
  std::printf("{\"event\": \"done\", \"written\": %" PRIu64 ", \"max_matched\": %u}\n", written, max_matched);
  std::fflush(stdout);
  dds_delete(pp);
  return 0;
}
