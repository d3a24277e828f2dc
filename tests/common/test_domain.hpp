// A DDS domain id of its own for a GoogleTest process that talks DDS (CTest runs each TEST in a
// process of its own, two at a time with -j2). The id used to be first + pid % count: two tests
// running at once could get the same id and hear each other (a CI run failed a memory test so,
// most likely). Now the process takes the first id of [first, first + count), from pid % count on,
// whose lock file in the temporary directory it can flock; it holds the lock until it exits, so
// no two test processes on the host (of this checkout or another) share an id while both run.
// FJM_TEST_DOMAIN, if set, is used as it is (to run a test on a chosen domain).
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace fjm::testing {

// Locks the id's file; true if this process now holds it (until it exits).
inline bool lock_test_domain(int domain) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
  const std::string path = dir + "/fjm-test-domain-" + std::to_string(domain) + ".lock";
  const int fd = open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  if (flock(fd, LOCK_EX | LOCK_NB) == 0) return true;  // fd stays open: the lock is held
  close(fd);
  return false;
}

inline int claim_test_domain_now(int first, int count) {
  if (const char* env = std::getenv("FJM_TEST_DOMAIN"); env != nullptr && *env != '\0')
    return std::atoi(env);
  const int start = static_cast<int>(getpid() % count);
  for (int i = 0; i < count; ++i) {
    const int domain = first + (start + i) % count;
    if (lock_test_domain(domain)) return domain;
  }
  return first + start;  // every id taken (more than `count` test processes at once)
}

// The id is claimed once per process (the first call's range counts); later calls return it.
inline int claim_test_domain(int first, int count) {
  static const int domain = claim_test_domain_now(first, count);
  return domain;
}

}  // namespace fjm::testing
