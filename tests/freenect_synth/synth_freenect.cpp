// A stand-in libfreenect for tests: one (or SYNTH_FREENECT_DEVICES) "Kinect" that streams
// FREENECT_DEPTH_MM frames at 30 Hz from freenect_process_events_timeout, and can be unplugged
// (SYNTH_FREENECT_LOSE_AFTER frames, then the error the real library returns when the USB device
// is gone) or stall (SYNTH_FREENECT_STALL_AFTER frames, then nothing and no error). It exports
// freenect_list_device_attributes, so the source takes it for a device library, not fakenect.
// Loaded by path (FreenectOptions::library); the environment is read at freenect_init.

#include <libfreenect.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {

struct Synth {
  int devices = 1, lose_after = -1, stall_after = -1, frames = 0;
  bool running = false;
  freenect_depth_cb cb = nullptr;
  void* user = nullptr;
  std::vector<std::uint16_t> depth = std::vector<std::uint16_t>(640 * 480);
  std::chrono::steady_clock::time_point next{};
} g;

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

freenect_context* const kCtx = reinterpret_cast<freenect_context*>(0x10);
freenect_device* const kDev = reinterpret_cast<freenect_device*>(0x20);

freenect_frame_mode mm_mode() {
  freenect_frame_mode m{};
  m.resolution = FREENECT_RESOLUTION_MEDIUM;
  m.depth_format = FREENECT_DEPTH_MM;
  m.bytes = 640 * 480 * 2;
  m.width = 640;
  m.height = 480;
  m.data_bits_per_pixel = 16;
  m.framerate = 30;
  m.is_valid = 1;
  return m;
}

}  // namespace

extern "C" {

int freenect_init(freenect_context** ctx, freenect_usb_context*) {
  g = Synth{};
  g.devices = env_int("SYNTH_FREENECT_DEVICES", 1);
  g.lose_after = env_int("SYNTH_FREENECT_LOSE_AFTER", -1);
  g.stall_after = env_int("SYNTH_FREENECT_STALL_AFTER", -1);
  *ctx = kCtx;
  return 0;
}
int freenect_shutdown(freenect_context*) { return 0; }
void freenect_set_log_level(freenect_context*, freenect_loglevel) {}
void freenect_set_log_callback(freenect_context*, freenect_log_cb) {}
void freenect_select_subdevices(freenect_context*, freenect_device_flags) {}
int freenect_num_devices(freenect_context*) { return g.devices; }
int freenect_list_device_attributes(freenect_context*, freenect_device_attributes** list) {
  *list = nullptr;
  return 0;
}
int freenect_open_device(freenect_context*, freenect_device** dev, int index) {
  if (index < 0 || index >= g.devices) return -1;
  *dev = kDev;
  return 0;
}
int freenect_close_device(freenect_device*) { return 0; }
void freenect_set_user(freenect_device*, void* user) { g.user = user; }
void* freenect_get_user(freenect_device*) { return g.user; }
void freenect_set_depth_callback(freenect_device*, freenect_depth_cb cb) { g.cb = cb; }
int freenect_get_depth_mode_count() { return 1; }
freenect_frame_mode freenect_get_depth_mode(int) { return mm_mode(); }
int freenect_set_depth_mode(freenect_device*, const freenect_frame_mode) { return 0; }
int freenect_start_depth(freenect_device*) {
  g.running = true;
  g.next = std::chrono::steady_clock::now();
  return 0;
}
int freenect_stop_depth(freenect_device*) {
  g.running = false;
  return 0;
}

int freenect_process_events_timeout(freenect_context*, timeval* timeout) {
  if (g.lose_after >= 0 && g.frames >= g.lose_after) return -4;  // LIBUSB_ERROR_NO_DEVICE
  const auto limit = std::chrono::steady_clock::now() + std::chrono::seconds(timeout->tv_sec) + std::chrono::microseconds(timeout->tv_usec);
  if (!g.running || (g.stall_after >= 0 && g.frames >= g.stall_after)) {
    std::this_thread::sleep_until(limit);
    return 0;
  }
  if (g.next > limit) {
    std::this_thread::sleep_until(limit);
    return 0;
  }
  std::this_thread::sleep_until(g.next);
  g.next += std::chrono::microseconds(1000000 / 30);
  // a wall at 1234 mm, and the frame number in the top-left pixel
  std::fill(g.depth.begin(), g.depth.end(), std::uint16_t(1234));
  g.depth[0] = std::uint16_t(1000 + g.frames);
  ++g.frames;
  if (g.cb) g.cb(kDev, g.depth.data(), std::uint32_t(g.frames));
  return 0;
}

}  // extern "C"
