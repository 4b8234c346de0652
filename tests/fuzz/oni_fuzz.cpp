// OpenNI recordings as far as our code reads them: oni_check's walk of the header and the record
// chain (OpenNiSource::open runs it before OpenNI's file driver, or the check process, sees the
// file). The input goes through a memory file, so the walk reads it exactly as it reads a
// recording on disk (open, fstat, pread).
#include <engine/input/oni_check.hpp>

#include "fuzz_support.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

using namespace engine;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = ::memfd_create("oni_fuzz", MFD_CLOEXEC);
  if (fd < 0) std::abort();
  for (std::size_t done = 0; done < size;) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) std::abort();
    done += std::size_t(n);
  }
  const std::string name = "/proc/self/fd/" + std::to_string(fd);
  auto st = input::oni_check(name);
  if (!st) fuzz::check_error(st.error(), name);
  ::close(fd);
  return 0;
}
