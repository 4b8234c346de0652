// engine_oni_probe FILE.oni: reads every depth frame of an OpenNI recording through
// OpenNI2's own file driver, in a process of its own, and exits 0 when all went well.
//
// Debian's libOniFile trusts what a recording says about its frames: a damaged one whose record
// sizes are consistent (what oni_check can see) can still make the driver read or write past its
// buffers. OpenNiSource::open runs this first (oni_check.hpp, oni_probe), so such a recording
// kills this process, not the engine. Exit codes: 0 read to the end, 2 OpenNI refused the file
// (the engine's own open then says why), 3 a frame smaller than its own size says (or of no
// pixels), 4 not one of the depth frames the recording counts could be read; a signal when the
// driver crashed.

#include <OpenNI.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace {

int fail(const char* what, const char* file) {
  // OpenNI's own reason, without the tabs and newlines it wraps it in ("" when it gave none)
  std::string why = openni::OpenNI::getExtendedError();
  const auto first = why.find_first_not_of(" \t\r\n"), last = why.find_last_not_of(" \t\r\n");
  why = first == std::string::npos ? std::string() : why.substr(first, last - first + 1);
  std::fprintf(stderr, "engine_oni_probe: %s: %s%s%s\n", file, what, why.empty() ? "" : ": ", why.c_str());
  return 2;
}

// The exit status is all the engine reads: _Exit skips the exit handlers and any teardown, so
// neither OpenNI's shutdown nor a sanitizer's leak report at exit can change it.
[[noreturn]] void end_process(int code) {
  std::fflush(nullptr);
  std::_Exit(code);
}

}  // namespace

static int run(int argc, char** argv) {
  const char* const usage =
      "usage: engine_oni_probe FILE.oni\n"
      "Reads every depth frame of an OpenNI recording through OpenNI2's file driver, in a process of its own (the engine runs it\n"
      "before opening a recording). Exit status: 0 read to the end, 2 OpenNI refused the file, 3 a frame smaller than its own\n"
      "size says, 4 none of the depth frames could be read; a signal when the driver crashed.\n";
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(usage, stdout);
    return 0;
  }
  if (argc != 2) {
    std::fputs(usage, stderr);
    return 2;
  }
  const char* file = argv[1];
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    std::fprintf(stderr, "engine_oni_probe: %s: %s\n", file, std::filesystem::exists(file, ec) ? "not a file" : "no such file");
    return 2;
  }
  // Once the device is open, every verdict ends the process at once (end_process), before this
  // function's destructors could close the stream and the device: Debian's libOniFile crashes
  // closing a recording in either order (its player thread walks the stream list unlocked and
  // calls back into OpenNI2 while the device closes), and a good recording was refused as
  // damaged, "killed by signal 11", one run in six to forty on a loaded machine.
  if (openni::OpenNI::initialize() != openni::STATUS_OK) return fail("OpenNI2 initialisation failed", file);
  openni::Device device;
  if (device.open(file) != openni::STATUS_OK) end_process(fail("cannot open", file));
  openni::PlaybackControl* playback = device.getPlaybackControl();
  if (!playback) end_process(fail("not a recording", file));
  playback->setSpeed(-1);  // manual: every frame, in order, as fast as they are asked for
  playback->setRepeatEnabled(false);
  // the depth stream, the one the engine reads (a colour stream costs seconds of decoding and is
  // never opened by the engine)
  if (!device.hasSensor(openni::SENSOR_DEPTH)) end_process(fail("no depth stream", file));
  openni::VideoStream stream;
  if (stream.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK || stream.start() != openni::STATUS_OK)
    end_process(fail("cannot start the depth stream", file));
  std::uint64_t checksum = 0;  // every byte of every frame is read, as a user of the frame would
  const int frames = playback->getNumberOfFrames(stream);
  int read = 0;
  for (; read < frames; ++read) {
    openni::VideoStream* wait[] = {&stream};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(wait, 1, &ready, 2000) != openni::STATUS_OK) break;
    openni::VideoFrameRef f;
    if (stream.readFrame(&f) != openni::STATUS_OK) break;
    const auto* bytes = static_cast<const unsigned char*>(f.getData());
    const long long size = f.getDataSize(), need = (long long)f.getStrideInBytes() * f.getHeight();
    if (!bytes || size < 0 || f.getWidth() <= 0 || f.getHeight() <= 0 || need > size) {
      std::fprintf(stderr, "engine_oni_probe: %s: frame %d holds %lld bytes, its size says %lld\n", file, read, size, need);
      end_process(3);
    }
    for (long long i = 0; i < size; ++i) checksum += bytes[i];
  }
  std::printf("%s: %d of %d depth frames read, byte sum %llu\n", file, read, frames, (unsigned long long)checksum);
  // none of the frames it counts can be read: the driver is stuck on the recording (it can then
  // hold a lock the engine's own reads wait on for ever)
  end_process(frames > 0 && read == 0 ? 4 : 0);
}

int main(int argc, char** argv) { end_process(run(argc, argv)); }
