// Cyclone DDS configuration written from the experiment config (a user never edits XML).
// The XML goes into CYCLONEDDS_URI (inline) before the participant is created, and a copy
// can be written next to the run's logs (runs/<name>/cyclonedds.<process>.xml).
//
// Settings and why (Cyclone DDS 0.10, measured on loopback):
//   Interfaces/NetworkInterface   transport.interface (name, or an address), checked with
//                                 getifaddrs first: an unknown one is a one-line error.
//   AllowMulticast false + Peers  unicast discovery: 127.0.0.1 on one host, else one peer per
//                                 line of transport.hosts_file.
//   ParticipantIndex auto         required for unicast discovery; MaxAutoParticipantIndex =
//                                 transport.max_participants (the default 9 caps a host at ~9
//                                 processes).
//   MaxMessageSize 65500B, FragmentSize 62000B, WhcHigh 8MB, SocketReceiveBufferSize
//   min=default max=8MiB          large samples (2 MB trajectories) at loopback speed; a min
//                                 above net.core.rmem_max would fail participant creation.
//   Discovery/LeaseDuration       transport.lease_s: how soon peers notice a killed process.
//   Internal/HeartbeatInterval    transport.heartbeat_interval_s (10 ms; Cyclone's default is
//                                 100 ms): a writer learns that its samples arrived only from the
//                                 reader's answer to a heartbeat, and an actor that waits for
//                                 acknowledgements (as actors did before consumption credits) idled ~80% of
//                                 the time at 100 ms (1 actor + learner: 5.2k vs 12.4k frames/s).
//   Domain id                     transport.domain_id (0..232).
//   Security (DDS Security)       transport.security_dir (empty: off): the built-in plugins of
//                                 DDS Security 1.1 (PKI-DH authentication, access control by
//                                 signed governance / permissions, AES-GCM cryptography) with the
//                                 files deploy/security.sh writes for one host, as file: URIs.
#pragma once

#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/status.h"

namespace ssc::dds {

struct TransportSettings {
  int domain_id = 0;
  std::string interface = "lo";
  bool interface_is_address = false;
  std::vector<std::string> peers;  // unicast discovery peers
  int max_participants = 100;
  double lease_s = 10;
  double heartbeat_interval_s = 0.01;
  std::string partition;  // "ssc." + experiment.name
  std::string security_dir;  // absolute once read; empty: DDS Security off
};

// The files of one host's DDS Security directory (deploy/security.sh writes them), by the
// Security element they fill.
struct SecurityFile {
  const char* section;  // Security/<section>
  const char* element;  // Security/<section>/<element>
  const char* file;     // name inside transport.security_dir
  const char* what;     // for the error message
};
inline constexpr SecurityFile kSecurityFiles[] = {
    {"Authentication", "IdentityCA", "identity_ca.pem", "identity CA certificate"},
    {"Authentication", "IdentityCertificate", "cert.pem", "identity certificate"},
    {"Authentication", "PrivateKey", "key.pem", "private key"},
    {"AccessControl", "PermissionsCA", "permissions_ca.pem", "permissions CA certificate"},
    {"AccessControl", "Governance", "governance.p7s", "signed governance document"},
    {"AccessControl", "Permissions", "permissions.p7s", "signed permissions document"},
};

// The transport.* keys (transport_keys.cc): ranges, defaults (those of TransportSettings) and
// docs.
const ConfigTable<TransportSettings>& TransportKeys();

// Reads the transport.* keys (their ranges were checked when set), checks that the interface
// exists, reads the hosts file and resolves the peers, and with transport.security_dir checks
// that every security file is readable. Errors are one line and name the offending value or file.
Result<TransportSettings> TransportFromConfig(const Config& cfg);

// Checks that `name_or_address` is a local interface name or one of its IPv4/IPv6 addresses.
// Sets *is_address when it matched an address.
Status CheckInterface(const std::string& name_or_address, bool* is_address = nullptr);
std::vector<std::string> LocalInterfaceNames();

// One peer per line; blank lines and '#' comments skipped. Unreadable or empty => error.
Result<std::vector<std::string>> ReadHostsFile(const std::string& path);

// Checks that every file of kSecurityFiles is a readable, non-empty regular file in `dir`.
Status CheckSecurityDir(const std::string& dir);

// The CycloneDDS XML document for these settings.
std::string CycloneXml(const TransportSettings& t);

// Sets CYCLONEDDS_URI to the inline XML (must run before the first participant of the
// process is created) and, if `copy_path` is non-empty, writes the XML there too.
Status ApplyTransport(const TransportSettings& t, const std::string& copy_path = "");

}  // namespace ssc::dds
