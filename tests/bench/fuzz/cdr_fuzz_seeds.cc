// cdr_fuzz_seeds DIR: writes the fuzz target's seed corpus (cdr_fuzz_entry.h SeedInputs), one
// file per valid sample, and prints how many. Generated at run time so nothing big is committed.
#include <cstdio>
#include <fstream>
#include <string>

#include "tests/bench/fuzz/cdr_fuzz_entry.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cdr_fuzz_seeds DIR\n");
    return 2;
  }
  // A private loopback domain no test or benchmark uses.
  const auto seeds = ssc::dds::fuzz::SeedInputs(/*domain_id=*/228);
  if (seeds.empty()) {
    std::fprintf(stderr, "cdr_fuzz_seeds: Cyclone DDS wrote no sample\n");
    return 1;
  }
  for (size_t i = 0; i < seeds.size(); ++i) {
    const std::string path = std::string(argv[1]) + "/seed_" + std::to_string(i);
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(seeds[i].data()), static_cast<std::streamsize>(seeds[i].size()));
    if (!f) {
      std::fprintf(stderr, "cdr_fuzz_seeds: cannot write %s\n", path.c_str());
      return 1;
    }
  }
  std::printf("%zu\n", seeds.size());
  return 0;
}
