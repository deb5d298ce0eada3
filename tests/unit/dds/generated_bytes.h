// Test helper: the bytes Cyclone's generated Trajectory type serializes a sample to, taken from
// a writer and reader of one participant in a private loopback domain (local delivery hands
// the writer's serdata to the reader). Call it while no other participant of `domain` exists.
#pragma once

#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cstdint>
#include <vector>

#include "common/dds/messages.h"

namespace ssc::dds {

inline std::vector<uint8_t> GeneratedTypeBytes(const Trajectory& msg, dds_domainid_t domain_id) {
  const dds_entity_t domain = dds_create_domain(
      domain_id, "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
                 "<AllowMulticast>false</AllowMulticast></General>");
  EXPECT_GT(domain, 0);
  const dds_entity_t p = dds_create_participant(domain_id, nullptr, nullptr);
  EXPECT_GT(p, 0);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t t = dds_create_topic(p, TopicTraits<Trajectory>::Descriptor(), "generated_bytes", q, nullptr);
  const dds_entity_t rd = dds_create_reader(p, t, q, nullptr);
  const dds_entity_t wr = dds_create_writer(p, t, q, nullptr);
  dds_delete_qos(q);
  EXPECT_EQ(dds_write(wr, &msg), DDS_RETCODE_OK);
  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  std::vector<uint8_t> bytes;
  if (dds_takecdr(rd, &sd, 1, &info, DDS_ANY_STATE) == 1) {
    bytes.resize(ddsi_serdata_size(sd));
    ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
    ddsi_serdata_unref(sd);
  }
  dds_delete(domain);
  return bytes;
}

}  // namespace ssc::dds
