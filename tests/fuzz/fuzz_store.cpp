// libFuzzer target: an arbitrary file as a learning history. The bytes are written to a temp
// file, opened with fjm::LearningStore(path, read_only = true) (what fjm-history does) and read:
// runs, last committed iteration, iteration rows, counts, traces and learning samples of the
// first iterations, integrity_check. Then the same bytes are opened read-write (what fjm-memory
// does at start) and read again. A std::runtime_error (or SQLite::Exception, one) is the expected
// answer to a bad file; a crash, UB, a leak or another exception is a finding.
// FJM_FUZZ_STRICT=1 adds the damaged-file oracle: a file the read-write open accepts
// must pass integrity_check.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "fjm/store/store.hpp"

namespace {

std::string g_dir;

void remove_db(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::remove((path + suffix).c_str());
}

void read_some(fjm::LearningStore& store) {
  int runs = 0;
  for (const auto& run : store.runs()) {
    if (++runs > 3) break;
    store.find_run(run.run_id);
    store.counts(run.run_id);
    const int last = store.last_committed(run.run_id);
    int rows = 0;
    for (const auto& row : store.iterations(run.run_id)) {
      if (++rows > 3) break;
      store.stored_checksum(run.run_id, row.figures.iteration);
      store.load_traces(run.run_id, row.figures.iteration);
    }
    if (last >= 0) {
      try {
        store.load_learning(run.run_id, last, run.dt);
      } catch (const std::runtime_error&) {
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = fjm::fuzz::temp_dir("fjm-fuzz-store");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = g_dir + "/h.db";
  remove_db(path);
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    fjm::LearningStore store(path, /*read_only=*/true);
    read_some(store);
    store.integrity_check();
  } catch (const std::runtime_error&) {
  }
  try {
    fjm::LearningStore store(path, /*read_only=*/false, fjm::Durability::Normal);
    if (fjm::fuzz::strict())
      fjm::fuzz::require(store.integrity_check() == "ok",
                         "read-write open accepted a file that fails integrity_check");
    read_some(store);
  } catch (const std::runtime_error&) {
  }
  remove_db(path);
  return 0;
}
