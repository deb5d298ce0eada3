// The Cyclone XML is generated from the config: interface, peers, participant index, the
// large-sample settings; every bad transport value is a one-line error naming it.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/dds/transport_config.h"
#include "tests/unit/scoped_temp_dir.h"

namespace ssc::dds {
namespace {

Config Cfg(const std::vector<std::string>& overrides) {
  auto c = Config::FromYaml("", overrides);
  EXPECT_TRUE(c.ok()) << c.status().message();
  return *c;
}

bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string TempFile(const test_util::ScopedTempDir& dir, const std::string& content) {
  const std::string path = dir.File("hosts");
  std::ofstream(path) << content;
  return path;
}

TEST(TransportConfigTest, LocalhostDefaults) {
  auto t = TransportFromConfig(Cfg({"experiment.name=exp1", "transport.domain_id=5", "transport.max_participants=40"}));
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->partition, "ssc.exp1");
  const std::string xml = CycloneXml(*t);
  EXPECT_TRUE(Contains(xml, "<Domain id=\"5\">"));
  EXPECT_TRUE(Contains(xml, "<NetworkInterface name=\"lo\"/>"));
  EXPECT_TRUE(Contains(xml, "<AllowMulticast>false</AllowMulticast>"));
  EXPECT_TRUE(Contains(xml, "<Peers><Peer address=\"127.0.0.1\"/></Peers>"));
  EXPECT_TRUE(Contains(xml, "<ParticipantIndex>auto</ParticipantIndex>"));
  EXPECT_TRUE(Contains(xml, "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>"));
  EXPECT_TRUE(Contains(xml, "<MaxMessageSize>65500B</MaxMessageSize>"));
  EXPECT_TRUE(Contains(xml, "<FragmentSize>62000B</FragmentSize>"));
  EXPECT_TRUE(Contains(xml, "<WhcHigh>8MB</WhcHigh>"));
  EXPECT_TRUE(Contains(xml, "<SocketReceiveBufferSize min=\"default\" max=\"8MiB\"/>"));
  EXPECT_TRUE(Contains(xml, "<LeaseDuration>10.000s</LeaseDuration>"));
}

TEST(TransportConfigTest, InterfaceByAddress) {
  auto t = TransportFromConfig(Cfg({"transport.interface=127.0.0.1"}));
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_TRUE(t->interface_is_address);
  EXPECT_TRUE(Contains(CycloneXml(*t), "<NetworkInterface address=\"127.0.0.1\"/>"));
}

TEST(TransportConfigTest, UnknownInterfaceNamed) {
  auto t = TransportFromConfig(Cfg({"transport.interface=nosuch0"}));
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(Contains(t.status().message(), "'nosuch0'")) << t.status().message();
  EXPECT_FALSE(Contains(t.status().message(), "\n"));
}

TEST(TransportConfigTest, HostsFileGivesOnePeerPerLine) {
  const test_util::ScopedTempDir tmp;
  const std::string path = TempFile(tmp, "# cluster\nnode-a\n\n  10.0.0.2  \nnode-c # gpu box\n");
  auto t = TransportFromConfig(Cfg({"transport.hosts_file=" + path}));
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->peers, (std::vector<std::string>{"node-a", "10.0.0.2", "node-c"}));
  EXPECT_TRUE(Contains(CycloneXml(*t), "<Peers><Peer address=\"node-a\"/><Peer address=\"10.0.0.2\"/><Peer address=\"node-c\"/></Peers>"));
}

TEST(TransportConfigTest, UnreadableOrEmptyHostsFile) {
  const test_util::ScopedTempDir tmp;
  auto t = TransportFromConfig(Cfg({"transport.hosts_file=/nonexistent/hosts.txt"}));
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(Contains(t.status().message(), "/nonexistent/hosts.txt")) << t.status().message();
  const std::string path = TempFile(tmp, "# nothing\n\n");
  t = TransportFromConfig(Cfg({"transport.hosts_file=" + path}));
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(Contains(t.status().message(), "lists no hosts")) << t.status().message();
}

TEST(TransportConfigTest, RangeErrorsNameTheKey) {
  for (const auto& [kv, key] : std::vector<std::pair<std::string, std::string>>{
           {"transport.domain_id=233", "transport.domain_id"},
           {"transport.domain_id=-1", "transport.domain_id"},
           {"transport.max_participants=120", "transport.max_participants"},
           {"transport.max_participants=0", "transport.max_participants"},
           {"transport.lease_s=0", "transport.lease_s"},
           {"transport.trajectory_queue=0", "transport.trajectory_queue"},
           {"transport.write_timeout_s=0", "transport.write_timeout_s"}}) {
    // The schema refuses the value when it is set, naming the key.
    auto c = Config::FromYaml("", {kv});
    ASSERT_FALSE(c.ok()) << kv;
    EXPECT_TRUE(Contains(c.status().message(), key)) << c.status().message();
  }
  EXPECT_TRUE(TransportFromConfig(Cfg({"transport.domain_id=232"})).ok());
}

TEST(TransportConfigTest, ApplySetsUriAndWritesCopy) {
  const test_util::ScopedTempDir tmp;
  auto t = TransportFromConfig(Cfg({}));
  ASSERT_TRUE(t.ok());
  const std::string path = TempFile(tmp, "");
  ASSERT_TRUE(ApplyTransport(*t, path).ok());
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(content, CycloneXml(*t) + "\n");
  ASSERT_NE(getenv("CYCLONEDDS_URI"), nullptr);
  EXPECT_EQ(std::string(getenv("CYCLONEDDS_URI")), CycloneXml(*t));
}

// A directory with every file deploy/security.sh leaves for one host (contents do not matter to
// the XML; Cyclone checks them when the participant is made).
std::string SecurityDir(const test_util::ScopedTempDir& tmp) {
  const std::string dir = tmp.File("sec");
  std::filesystem::create_directory(dir);
  for (const SecurityFile& f : kSecurityFiles) std::ofstream(dir + "/" + f.file) << "x\n";
  return dir;
}

TEST(TransportConfigTest, SecurityOffByDefault) {
  auto t = TransportFromConfig(Cfg({}));
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_TRUE(t->security_dir.empty());
  EXPECT_FALSE(Contains(CycloneXml(*t), "<Security>"));
}

TEST(TransportConfigTest, SecurityDirGivesPluginsAndFileUris) {
  const test_util::ScopedTempDir tmp;
  const std::string dir = SecurityDir(tmp);
  auto t = TransportFromConfig(Cfg({"transport.security_dir=" + dir + "/"}));
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->security_dir, dir);
  const std::string xml = CycloneXml(*t);
  // One Security section (0.10's name; DDSSecurity is its deprecated alias) inside the Domain,
  // the three built-in plugins, each file once.
  const auto sec = xml.find("<Security>");
  ASSERT_NE(sec, std::string::npos) << xml;
  EXPECT_EQ(xml.find("<Security>", sec + 1), std::string::npos);
  EXPECT_LT(xml.find("<Domain id="), sec);
  EXPECT_LT(sec, xml.find("</Security></Domain></CycloneDDS>"));
  for (const char* part :
       {"<Authentication><Library path=\"dds_security_auth\" initFunction=\"init_authentication\" "
        "finalizeFunction=\"finalize_authentication\"/>",
        "<Cryptographic><Library path=\"dds_security_crypto\" initFunction=\"init_crypto\" "
        "finalizeFunction=\"finalize_crypto\"/></Cryptographic>",
        "<AccessControl><Library path=\"dds_security_ac\" initFunction=\"init_access_control\" "
        "finalizeFunction=\"finalize_access_control\"/>"}) {
    EXPECT_TRUE(Contains(xml, part)) << part << "\n" << xml;
  }
  const std::string auth = xml.substr(xml.find("<Authentication>"), xml.find("</Authentication>") - xml.find("<Authentication>"));
  const std::string ac = xml.substr(xml.find("<AccessControl>"), xml.find("</AccessControl>") - xml.find("<AccessControl>"));
  EXPECT_TRUE(Contains(auth, "<IdentityCA>file:" + dir + "/identity_ca.pem</IdentityCA>")) << auth;
  EXPECT_TRUE(Contains(auth, "<IdentityCertificate>file:" + dir + "/cert.pem</IdentityCertificate>")) << auth;
  EXPECT_TRUE(Contains(auth, "<PrivateKey>file:" + dir + "/key.pem</PrivateKey>")) << auth;
  EXPECT_TRUE(Contains(ac, "<PermissionsCA>file:" + dir + "/permissions_ca.pem</PermissionsCA>")) << ac;
  EXPECT_TRUE(Contains(ac, "<Governance>file:" + dir + "/governance.p7s</Governance>")) << ac;
  EXPECT_TRUE(Contains(ac, "<Permissions>file:" + dir + "/permissions.p7s</Permissions>")) << ac;
}

TEST(TransportConfigTest, RelativeSecurityDirBecomesAbsolute) {
  const test_util::ScopedTempDir tmp;
  const std::string dir = SecurityDir(tmp);
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(tmp.path());
  auto t = TransportFromConfig(Cfg({"transport.security_dir=sec"}));
  std::filesystem::current_path(cwd);
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(std::filesystem::path(t->security_dir), std::filesystem::weakly_canonical(dir));
  EXPECT_TRUE(Contains(CycloneXml(*t), "file:" + t->security_dir + "/cert.pem"));
}

TEST(TransportConfigTest, MissingSecurityFileNamed) {
  const test_util::ScopedTempDir tmp;
  auto t = TransportFromConfig(Cfg({"transport.security_dir=/nonexistent/sec"}));
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(Contains(t.status().message(), "'/nonexistent/sec'")) << t.status().message();
  const std::string dir = SecurityDir(tmp);
  for (const SecurityFile& f : kSecurityFiles) {
    const std::string path = dir + "/" + f.file;
    std::filesystem::rename(path, path + ".away");
    t = TransportFromConfig(Cfg({"transport.security_dir=" + dir}));
    ASSERT_FALSE(t.ok()) << f.file;
    EXPECT_TRUE(Contains(t.status().message(), "'" + path + "'")) << t.status().message();
    EXPECT_FALSE(Contains(t.status().message(), "\n"));
    std::ofstream(path).flush();  // present but empty: refused too
    t = TransportFromConfig(Cfg({"transport.security_dir=" + dir}));
    ASSERT_FALSE(t.ok()) << f.file << " empty";
    EXPECT_TRUE(Contains(t.status().message(), "'" + path + "'")) << t.status().message();
    std::filesystem::remove(path);
    std::filesystem::rename(path + ".away", path);
  }
  EXPECT_TRUE(TransportFromConfig(Cfg({"transport.security_dir=" + dir})).ok());
}

TEST(TransportConfigTest, SecuredDomainAbove230Refused) {
  const test_util::ScopedTempDir tmp;
  const std::string dir = SecurityDir(tmp);
  EXPECT_TRUE(TransportFromConfig(Cfg({"transport.security_dir=" + dir, "transport.domain_id=230"})).ok());
  auto t = TransportFromConfig(Cfg({"transport.security_dir=" + dir, "transport.domain_id=231"}));
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(Contains(t.status().message(), "transport.domain_id 231")) << t.status().message();
  EXPECT_TRUE(TransportFromConfig(Cfg({"transport.domain_id=231"})).ok());  // plain: any domain
}

}  // namespace
}  // namespace ssc::dds
