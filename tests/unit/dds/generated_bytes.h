// Test helper: the bytes Cyclone's generated type serializes a sample to
// (deploy/tools/synthetic.h GeneratedTypeBytes), failing the test when there are none.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "deploy/tools/synthetic.h"

namespace ssc::dds {

template <class Msg>
std::vector<uint8_t> GeneratedTypeBytesOrFail(const Msg& msg, dds_domainid_t domain_id, bool xcdr2 = false) {
  std::vector<uint8_t> bytes = GeneratedTypeBytes(msg, domain_id, xcdr2);
  EXPECT_FALSE(bytes.empty()) << "Cyclone wrote no sample in domain " << domain_id;
  return bytes;
}

}  // namespace ssc::dds
