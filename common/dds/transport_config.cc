#include "common/dds/transport_config.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

namespace ssc::dds {
namespace {


std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// The Security section (Cyclone 0.10's name; DDSSecurity is a deprecated alias): the three
// built-in plugins (Debian installs them where its libddsc looks by library name) and one file:
// URI per element of kSecurityFiles.
std::string SecurityXml(const std::string& dir) {
  struct Plugin {
    const char* section;
    const char* library;
    const char* suffix;  // of init_<suffix> / finalize_<suffix>
  };
  static constexpr Plugin kPlugins[] = {{"Authentication", "dds_security_auth", "authentication"},
                                        {"Cryptographic", "dds_security_crypto", "crypto"},
                                        {"AccessControl", "dds_security_ac", "access_control"}};
  std::ostringstream x;
  x << "<Security>";
  for (const Plugin& p : kPlugins) {
    x << "<" << p.section << "><Library path=\"" << p.library << "\" initFunction=\"init_" << p.suffix
      << "\" finalizeFunction=\"finalize_" << p.suffix << "\"/>";
    for (const SecurityFile& f : kSecurityFiles) {
      if (std::string_view(f.section) != p.section) continue;
      x << "<" << f.element << ">file:" << XmlEscape(dir + "/" + f.file) << "</" << f.element << ">";
    }
    x << "</" << p.section << ">";
  }
  x << "</Security>";
  return x.str();
}

}  // namespace

std::vector<std::string> LocalInterfaceNames() {
  std::set<std::string> names;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return {};
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (a->ifa_name) names.insert(a->ifa_name);
  }
  freeifaddrs(list);
  return {names.begin(), names.end()};
}

Status CheckInterface(const std::string& want, bool* is_address) {
  if (want.empty()) return InvalidArgument("transport.interface is empty (use 'lo' for localhost)");
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return Unavailable("cannot list network interfaces (getifaddrs failed)");
  bool by_name = false, by_addr = false;
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (a->ifa_name && want == a->ifa_name) by_name = true;
    if (!a->ifa_addr) continue;
    char buf[INET6_ADDRSTRLEN] = {0};
    if (a->ifa_addr->sa_family == AF_INET) {
      inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(a->ifa_addr)->sin_addr, buf, sizeof buf);
    } else if (a->ifa_addr->sa_family == AF_INET6) {
      inet_ntop(AF_INET6, &reinterpret_cast<sockaddr_in6*>(a->ifa_addr)->sin6_addr, buf, sizeof buf);
    }
    if (buf[0] && want == buf) by_addr = true;
  }
  freeifaddrs(list);
  if (is_address) *is_address = !by_name && by_addr;
  if (by_name || by_addr) return Status::Ok();
  std::string known;
  for (const auto& n : LocalInterfaceNames()) known += (known.empty() ? "" : ", ") + n;
  return NotFound(fmt::format("transport.interface '{}' is not a network interface or address of this host "
                              "(interfaces: {})", want, known));
}

Result<std::vector<std::string>> ReadHostsFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound(fmt::format("transport.hosts_file '{}' cannot be read", path));
  std::vector<std::string> hosts;
  std::string line;
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = Trim(line);
    if (line.empty()) continue;
    if (line.find_first_of(" \t<>&\"") != std::string::npos) {
      return InvalidArgument(fmt::format("transport.hosts_file '{}': bad host line '{}' (one host per line)", path, line));
    }
    hosts.push_back(line);
  }
  if (hosts.empty()) return InvalidArgument(fmt::format("transport.hosts_file '{}' lists no hosts", path));
  return hosts;
}

Status CheckSecurityDir(const std::string& dir) {
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return NotFound(fmt::format("transport.security_dir '{}' is not a directory (deploy/security.sh writes one per host)", dir));
  }
  for (const SecurityFile& f : kSecurityFiles) {
    const std::string path = dir + "/" + f.file;
    std::ifstream in(path, std::ios::binary);
    if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || !in || in.peek() == std::ifstream::traits_type::eof()) {
      return NotFound(fmt::format("transport.security_dir: {} '{}' is missing, unreadable or empty", f.what, path));
    }
  }
  return Status::Ok();
}

Result<TransportSettings> TransportFromConfig(const Config& cfg) {
  SSC_ASSIGN_OR_RETURN(TransportSettings t, TransportKeys().Read(cfg));
  SSC_RETURN_IF_ERROR(CheckInterface(t.interface, &t.interface_is_address));
  const std::string& hosts = cfg.Str("transport.hosts_file");
  if (hosts.empty()) {
    t.peers = {"127.0.0.1"};
  } else {
    SSC_ASSIGN_OR_RETURN(t.peers, ReadHostsFile(hosts));
  }
  const std::string& name = cfg.Str("experiment.name");
  if (name.empty()) return InvalidArgument("experiment.name is empty (it names the DDS partition)");
  t.partition = "ssc." + name;
  if (!t.security_dir.empty()) {
    // Absolute, so the URIs in the XML do not depend on the process's working directory.
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(t.security_dir, ec);
    if (!ec) t.security_dir = abs.lexically_normal().string();
    while (t.security_dir.size() > 1 && t.security_dir.back() == '/') t.security_dir.pop_back();
    SSC_RETURN_IF_ERROR(CheckSecurityDir(t.security_dir));
    // Cyclone 0.10's access-control parser refuses a governance or permissions domain above
    // 230; deploy/security.sh's documents cover 0..230.
    if (t.domain_id > 230) {
      return InvalidArgument(fmt::format("transport.domain_id {} cannot be secured: DDS Security covers domains 0..230",
                                         t.domain_id));
    }
  }
  return t;
}

std::string CycloneXml(const TransportSettings& t) {
  std::ostringstream x;
  x << "<CycloneDDS xmlns=\"https://cdds.io/config\">"
    << "<Domain id=\"" << t.domain_id << "\">"
    << "<General>"
    << "<Interfaces><NetworkInterface " << (t.interface_is_address ? "address" : "name") << "=\""
    << XmlEscape(t.interface) << "\"/></Interfaces>"
    << "<AllowMulticast>false</AllowMulticast>"
    << "<MaxMessageSize>65500B</MaxMessageSize>"
    << "<FragmentSize>62000B</FragmentSize>"
    << "</General>"
    << "<Discovery>"
    << "<ParticipantIndex>auto</ParticipantIndex>"
    << "<MaxAutoParticipantIndex>" << t.max_participants << "</MaxAutoParticipantIndex>"
    << "<Peers>";
  for (const auto& p : t.peers) x << "<Peer address=\"" << XmlEscape(p) << "\"/>";
  x << "</Peers>"
    << "<LeaseDuration>" << fmt::format("{:.3f}", t.lease_s) << "s</LeaseDuration>"
    << "</Discovery>"
    << "<Internal>"
    << "<Watermarks><WhcHigh>8MB</WhcHigh></Watermarks>"
    << "<HeartbeatInterval min=\"1ms\" minsched=\"2ms\">" << fmt::format("{:.0f}", t.heartbeat_interval_s * 1e6)
    << "us</HeartbeatInterval>"
    << "<SocketReceiveBufferSize min=\"default\" max=\"8MiB\"/>"
    << "</Internal>"
    << "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing>";
  if (!t.security_dir.empty()) x << SecurityXml(t.security_dir);
  x << "</Domain></CycloneDDS>";
  return x.str();
}

Status ApplyTransport(const TransportSettings& t, const std::string& copy_path) {
  const std::string xml = CycloneXml(t);
  if (!copy_path.empty()) {
    std::ofstream out(copy_path, std::ios::trunc);
    out << xml << "\n";
    if (!out) return Unavailable(fmt::format("cannot write the Cyclone DDS config copy '{}'", copy_path));
  }
  if (setenv("CYCLONEDDS_URI", xml.c_str(), 1) != 0) return Internal("setenv(CYCLONEDDS_URI) failed");
  return Status::Ok();
}

}  // namespace ssc::dds
