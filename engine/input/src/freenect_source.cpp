#include <engine/input/freenect_source.hpp>

#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/core/text.hpp>

#include <libfreenect.h>

#include <nlohmann/json.hpp>

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#ifndef ENGINE_FREENECT_SONAME
#define ENGINE_FREENECT_SONAME "libfreenect.so.0.5"
#endif
#ifndef ENGINE_FAKENECT_DIR
#define ENGINE_FAKENECT_DIR ""
#endif

namespace engine::input {
namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr std::size_t kPixels = std::size_t(kWidth) * kHeight;
constexpr std::size_t kFrameBytes = kPixels * sizeof(std::uint16_t);
constexpr int kLibusbErrorInterrupted = -10;  // LIBUSB_ERROR_INTERRUPTED: a signal, not a lost device
using Clock = std::chrono::steady_clock;

// The functions used, resolved from whichever libfreenect was loaded. Only ones that fakenect
// 0.5.3 also exports are required: a program bound to a symbol the replay library lacks would die
// at the first call instead of failing here.
struct FreenectLib {
  std::string name, path;
  bool replay = false;  // fakenect: no USB device enumeration in the library
  decltype(&::freenect_init) init = nullptr;
  decltype(&::freenect_shutdown) shutdown = nullptr;
  decltype(&::freenect_set_log_level) set_log_level = nullptr;
  decltype(&::freenect_set_log_callback) set_log_callback = nullptr;
  decltype(&::freenect_select_subdevices) select_subdevices = nullptr;
  decltype(&::freenect_num_devices) num_devices = nullptr;
  decltype(&::freenect_open_device) open_device = nullptr;
  decltype(&::freenect_close_device) close_device = nullptr;
  decltype(&::freenect_set_user) set_user = nullptr;
  decltype(&::freenect_get_user) get_user = nullptr;
  decltype(&::freenect_set_depth_callback) set_depth_callback = nullptr;
  decltype(&::freenect_get_depth_mode_count) get_depth_mode_count = nullptr;
  decltype(&::freenect_get_depth_mode) get_depth_mode = nullptr;
  decltype(&::freenect_set_depth_mode) set_depth_mode = nullptr;
  decltype(&::freenect_start_depth) start_depth = nullptr;
  decltype(&::freenect_stop_depth) stop_depth = nullptr;
  decltype(&::freenect_process_events_timeout) process_events_timeout = nullptr;
};

// Loaded libraries stay for the process (as NiTE2 does): libfreenect keeps global USB state, and
// fakenect global replay state, that a dlclose would leave dangling.
core::Result<const FreenectLib*> freenect_load(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<FreenectLib>> loaded;
  std::lock_guard lock(mutex);
  if (auto it = loaded.find(name); it != loaded.end()) return it->second.get();
  void* handle = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    return core::fail(core::ErrorCode::not_found,
                      "no Kinect found through libfreenect: the library {} cannot be loaded ({}); install the Debian package "
                      "libfreenect0.5",
                      name, why ? why : "not found");
  }
  auto lib = std::make_unique<FreenectLib>();
  lib->name = name;
  link_map* map = nullptr;
  lib->path = dlinfo(handle, RTLD_DI_LINKMAP, &map) == 0 && map && map->l_name ? map->l_name : name;
  std::string missing;
  auto sym = [&](auto& fn, const char* symbol) {
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, symbol));
    if (!fn) missing += (missing.empty() ? "" : ", ") + std::string(symbol);
  };
  sym(lib->init, "freenect_init");
  sym(lib->shutdown, "freenect_shutdown");
  sym(lib->set_log_level, "freenect_set_log_level");
  sym(lib->set_log_callback, "freenect_set_log_callback");
  sym(lib->select_subdevices, "freenect_select_subdevices");
  sym(lib->num_devices, "freenect_num_devices");
  sym(lib->open_device, "freenect_open_device");
  sym(lib->close_device, "freenect_close_device");
  sym(lib->set_user, "freenect_set_user");
  sym(lib->get_user, "freenect_get_user");
  sym(lib->set_depth_callback, "freenect_set_depth_callback");
  sym(lib->get_depth_mode_count, "freenect_get_depth_mode_count");
  sym(lib->get_depth_mode, "freenect_get_depth_mode");
  sym(lib->set_depth_mode, "freenect_set_depth_mode");
  sym(lib->start_depth, "freenect_start_depth");
  sym(lib->stop_depth, "freenect_stop_depth");
  sym(lib->process_events_timeout, "freenect_process_events_timeout");
  if (!missing.empty())
    return core::fail(core::ErrorCode::unsupported, "no Kinect found through libfreenect: {} lacks {}", lib->path, missing);
  // fakenect (0.5.3 and 0.6) implements only what an application streams with: the library that
  // can enumerate USB devices is the real one
  lib->replay = dlsym(handle, "freenect_list_device_attributes") == nullptr;
  auto* out = lib.get();
  loaded.emplace(name, std::move(lib));
  return static_cast<const FreenectLib*>(out);
}

// fakenect reads its index once per process (the file stays open at its end), so a second
// replay in the same process would see an empty recording
std::atomic<bool> g_fakenect_replayed{false};

void freenect_log(freenect_context*, freenect_loglevel, const char* msg) {
  // libfreenect's own messages (e.g. "USB device disappeared") go to the debug log: the source
  // reports what matters once, in its own words
  std::string_view m = msg ? msg : "";
  while (!m.empty() && (m.back() == '\n' || m.back() == '\r')) m.remove_suffix(1);
  core::log_debug("libfreenect: {}", m);
}

// What fakenect would do with a recording folder, checked first: fakenect calls exit(1) on a
// missing INDEX.txt or a missing frame file, and copies 614400 bytes from a depth file however
// short it is. Returns the number of depth frames the index lists.
core::Result<std::size_t> fakenect_check(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    return core::fail(core::ErrorCode::not_found,
                      "no Kinect found through libfreenect: fakenect replays FAKENECT_PATH={}, which is not a folder",
                      core::name_sanitize(folder.string()));
  const auto index_path = folder / "INDEX.txt";
  if (!std::filesystem::exists(index_path, ec))
    return core::fail(core::ErrorCode::not_found,
                      "no Kinect found through libfreenect: fakenect replays FAKENECT_PATH={}, which has no INDEX.txt (not a "
                      "fakenect recording)",
                      core::name_sanitize(folder.string()));
  ENGINE_TRY(index, core::read_file(index_path, std::uint64_t(64) << 20));
  std::size_t depth = 0, line_no = 0, at = 0;
  constexpr double kMaxFrameGap_s = 10.0;
  double last_s = 0.0;
  bool have_last = false;
  while (at < index.size()) {
    const std::size_t end = std::min(index.find('\n', at), index.size());
    const std::string line = index.substr(at, end - at);
    at = end + 1;
    ++line_no;
    if (line.empty()) break;  // fakenect ends the replay at an empty line
    char type = 0;
    double time_s = 0.0;
    unsigned stamp = 0;
    if (std::sscanf(line.c_str(), "%c-%lf-%u", &type, &time_s, &stamp) != 3 || (type != 'd' && type != 'r' && type != 'a'))
      return core::fail(core::ErrorCode::parse_error, "{}:{}: '{}' is not a fakenect frame name (d|r|a-TIME-STAMP.ext)",
                        index_path.string(), line_no, core::excerpt(line));
    // fakenect sleeps from frame to frame as long as their times say: a time that is not finite or
    // a gap of hours would keep its replay thread asleep (and the engine's exit waiting on it)
    if (!std::isfinite(time_s) || time_s < 0.0 || time_s > 1e7)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: frame time '{}' is not a time in seconds", index_path.string(), line_no,
                        core::excerpt(line));
    if (have_last && (time_s < last_s || time_s - last_s > kMaxFrameGap_s))
      return core::fail(core::ErrorCode::parse_error, "{}:{}: frame time {} s comes {} s after the one before (0 to {} s: fakenect sleeps that long)",
                        index_path.string(), line_no, time_s, time_s - last_s, kMaxFrameGap_s);
    last_s = time_s, have_last = true;
    const auto file = folder / line;
    if (auto s = core::check_regular_file(file, std::uint64_t(16) << 20); !s)
      return core::fail(core::ErrorCode::not_found, "{}:{}: {}", index_path.string(), line_no, s.error().message);
    if (type != 'd') continue;
    ++depth;
    // a one-line PGM header, then the frame (only the header is read: recordings run to GBs)
    char head[65] = {};
    std::ifstream in(file, std::ios::binary);
    in.read(head, 64);
    const std::string_view header(head, std::size_t(in.gcount()));
    const auto header_end = header.find('\n');
    const auto size = std::filesystem::file_size(file, ec);
    if (ec || header_end == std::string::npos || size - header_end - 1 < kFrameBytes)
      return core::fail(core::ErrorCode::parse_error,
                        "{}: not a fakenect depth frame (a one-line PGM header, then {} bytes of 640x480 uint16)", file.string(),
                        kFrameBytes);
  }
  if (depth == 0)
    return core::fail(core::ErrorCode::not_found, "no Kinect found through libfreenect: the fakenect recording {} holds no depth frame",
                      index_path.string());
  return depth;
}

// device.json as fakenect-record 0.6 writes it (and fakenect_write): the zero-plane parameters
// under reg_info, const_shift at the top.
core::Result<KinectDepthCalibration> calibration_load(const std::filesystem::path& file) {
  ENGINE_TRY(text, core::read_file(file, std::uint64_t(1) << 20));
  auto js = nlohmann::json::parse(text, nullptr, false);
  KinectDepthCalibration c;
  auto number = [&](const nlohmann::json* obj, const char* key, double& out) -> bool {
    if (!obj || !obj->is_object() || !obj->contains(key) || !(*obj)[key].is_number()) return false;
    out = (*obj)[key].get<double>();
    return std::isfinite(out) && out > 0.0;
  };
  const nlohmann::json* zp = nullptr;
  if (js.is_object() && js.contains("reg_info") && js["reg_info"].is_object() && js["reg_info"].contains("zero_plane_info"))
    zp = &js["reg_info"]["zero_plane_info"];
  if (!number(zp, "dcmos_emitter_distance", c.dcmos_emitter_distance_cm) || !number(zp, "reference_distance", c.reference_distance_mm) ||
      !number(zp, "reference_pixel_size", c.reference_pixel_size_mm) || !number(&js, "const_shift", c.const_shift))
    return core::fail(core::ErrorCode::parse_error,
                      "{}: not a fakenect device.json (needs positive reg_info.zero_plane_info.dcmos_emitter_distance, "
                      "reference_distance, reference_pixel_size and const_shift)",
                      file.string());
  return c;
}

std::string pgm_name(double time_s, unsigned stamp) { return fmt::format("d-{:.6f}-{}.pgm", time_s, stamp); }

}  // namespace

std::array<std::uint16_t, 2048> kinect_raw_to_mm_table(const KinectDepthCalibration& c) {
  // libfreenect's model (registration.c, freenect_raw_to_mm): the raw value is 4 x the
  // disparity shift plus a device offset; the shift, in pixels of the IR sensor at the reference
  // plane, is a parallax `metric` against the projector baseline, and by similar triangles
  // depth = 10 R (1 + metric / (E - metric)). Depth grows without bound as metric -> E.
  std::array<std::uint16_t, 2048> table{};
  for (int raw = 0; raw < 2048; ++raw) {
    if (raw == kKinectRawNoValue) continue;
    const double fixed_ref_x = (double(raw) - 4.0 * c.const_shift) / 4.0 - 0.375;
    const double metric = fixed_ref_x * c.reference_pixel_size_mm;
    const double gap = c.dcmos_emitter_distance_cm - metric;
    if (gap <= 0.0) continue;  // at or past infinity
    const double mm = 10.0 * (metric * c.reference_distance_mm / gap + c.reference_distance_mm);
    if (!(mm >= 1.0) || mm >= double(kKinectMaxMm)) continue;
    table[std::size_t(raw)] = std::uint16_t(mm);  // truncated, as libfreenect's table
  }
  return table;
}

std::uint16_t kinect_mm_to_raw(const std::array<std::uint16_t, 2048>& table, std::uint16_t mm) {
  if (mm == 0) return kKinectRawNoValue;
  // the valid raws are 0..last, depth increasing (never decreasing) with raw
  std::size_t last = 0;
  while (last + 1 < table.size() && table[last + 1] != 0 && table[last + 1] >= table[last]) ++last;
  if (table[0] == 0 || mm < table[0]) return kKinectRawNoValue;
  const auto* begin = table.data();
  const auto* hi = std::lower_bound(begin, begin + last + 1, mm);
  if (hi == begin + last + 1) {
    const double half_step = last > 0 ? 0.5 * double(table[last] - table[last - 1]) : 0.0;
    return double(mm) - double(table[last]) <= half_step ? std::uint16_t(last) : kKinectRawNoValue;
  }
  if (hi == begin) return 0;
  const auto* lo = hi - 1;
  // ties go to the nearer raw, the lower one on an exact tie
  return std::uint16_t((mm - *lo <= *hi - mm ? lo : hi) - begin);
}

std::filesystem::path fakenect_library_dir() {
  std::filesystem::path dir = ENGINE_FAKENECT_DIR;
  std::error_code ec;
  if (dir.empty() || !std::filesystem::exists(dir / ENGINE_FREENECT_SONAME, ec)) return {};
  return dir;
}

struct FreenectSource::Impl {
  const FreenectLib* lib = nullptr;
  FreenectOptions options;
  freenect_context* ctx = nullptr;
  freenect_device* dev = nullptr;
  bool depth_started = false;
  bool mm_mode = false;  // FREENECT_DEPTH_MM from the library, else 11-bit through raw_to_mm
  std::array<std::uint16_t, 2048> raw_to_mm{};
  std::string what;      // describe()
  std::size_t replay_frames = 0;

  std::thread thread;
  std::atomic<bool> stop{false};
  mutable std::mutex mutex;
  struct Arrived {
    bodytrack::DepthFrame frame;
    Clock::time_point at;
  };
  std::deque<Arrived> queue;  // guarded by mutex, as are the fields below
  std::uint64_t received = 0, dropped = 0;
  bool lost = false, ended = false;
  std::string lost_reason;
  Clock::time_point last_frame_at = Clock::now();
  double last_time_s = -1e300;  // poll's last time stamp (poll's thread only)

  ~Impl() {
    stop = true;
    if (thread.joinable()) thread.join();
    // the capture thread is gone: nothing else calls into the library now
    if (dev) {
      if (depth_started) lib->stop_depth(dev);
      lib->close_device(dev);
    }
    if (ctx) lib->shutdown(ctx);
  }

  static void on_depth(freenect_device* device, void* data, std::uint32_t) {
    auto* self = static_cast<Impl*>(Impl::current_lib->get_user(device));
    if (self && data) self->take(data);
  }
  // The callback has no user pointer of its own: freenect_get_user needs the library that
  // delivered it. One library serves a process (freenect_load keeps one per name, and a process
  // opens one Kinect library), so it is kept here.
  static inline const FreenectLib* current_lib = nullptr;

  void take(const void* data) {
    Arrived a;
    a.at = Clock::now();
    a.frame.intrinsics = bodytrack::DepthIntrinsics::kinect_v1(kWidth, kHeight);
    a.frame.mm.resize(kPixels);
    // copied before it is read: fakenect hands out its file buffer just past the PGM header, at
    // any (often odd) address
    std::uint16_t* out = a.frame.mm.data();
    std::memcpy(out, data, kFrameBytes);
    if (mm_mode) {
      for (std::size_t i = 0; i < kPixels; ++i) out[i] = out[i] >= kKinectMaxMm ? 0 : out[i];  // 10000: libfreenect's "too far"
    } else {
      for (std::size_t i = 0; i < kPixels; ++i) out[i] = raw_to_mm[out[i] & 2047u];
    }
    std::lock_guard lock(mutex);
    queue.push_back(std::move(a));
    ++received;
    last_frame_at = queue.back().at;
    if (queue.size() > std::max<std::size_t>(options.max_queued, 1)) {
      queue.pop_front();
      ++dropped;
    }
  }

  void run() {
    const auto started = Clock::now();
    while (!stop) {
      timeval timeout{0, 100000};
      const int r = lib->process_events_timeout(ctx, &timeout);
      if (r == kLibusbErrorInterrupted) continue;
      std::lock_guard lock(mutex);
      if (r < 0) {
        // fakenect returns -1 at the end of its index; the real library when the device is gone
        if (lib->replay) {
          ended = true;
        } else {
          lost = true;
          lost_reason = fmt::format("Kinect #{} lost (libfreenect error {}: unplugged, or its power supply off)", options.device_index, r);
        }
        return;
      }
      if (!lib->replay && options.stall_timeout_s > 0.0) {
        const auto since = received > 0 ? last_frame_at : started;
        if (std::chrono::duration<double>(Clock::now() - since).count() > options.stall_timeout_s + (received > 0 ? 0.0 : 5.0)) {
          lost = true;
          lost_reason = fmt::format("Kinect #{} lost: no depth frame for {:.0f} s", options.device_index, options.stall_timeout_s);
          return;
        }
      }
    }
  }
};

FreenectSource::FreenectSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FreenectSource::~FreenectSource() = default;

core::Result<std::unique_ptr<FreenectSource>> FreenectSource::open(const FreenectOptions& options) {
  if (options.device_index < 0)
    return core::fail(core::ErrorCode::invalid_argument, "Kinect index {} is negative", options.device_index);
  ENGINE_TRY(lib, freenect_load(options.library.empty() ? std::string(ENGINE_FREENECT_SONAME) : options.library));
  if (Impl::current_lib && Impl::current_lib != lib)
    return core::fail(core::ErrorCode::unsupported, "libfreenect {} is in use in this process; {} cannot be used beside it",
                      Impl::current_lib->path, lib->path);
  auto impl = std::make_unique<Impl>();
  impl->lib = lib;
  impl->options = options;
  KinectDepthCalibration calibration;
  std::filesystem::path replay_folder;
  if (lib->replay) {
    const char* env = std::getenv("FAKENECT_PATH");
    if (!env || !*env)
      return core::fail(core::ErrorCode::not_found,
                        "no Kinect found through libfreenect: {} is fakenect's replay library and FAKENECT_PATH (the folder of a "
                        "fakenect recording) is not set",
                        lib->path);
    replay_folder = env;
    ENGINE_TRY(frames, fakenect_check(replay_folder));
    impl->replay_frames = frames;
    std::error_code ec;
    if (std::filesystem::exists(replay_folder / "device.json", ec)) {
      ENGINE_TRY(c, calibration_load(replay_folder / "device.json"));
      calibration = c;
    }
    if (g_fakenect_replayed.exchange(true))
      return core::fail(core::ErrorCode::unsupported,
                        "fakenect replays one recording per process, and one was already replayed here ({} not opened)",
                        core::name_sanitize(replay_folder.string()));
  }
  Impl::current_lib = lib;
  if (const int r = lib->init(&impl->ctx, nullptr); r < 0 || !impl->ctx) {
    impl->ctx = nullptr;
    return core::fail(core::ErrorCode::not_found,
                      "no Kinect found through libfreenect ({}): USB cannot be used here (freenect_init failed with {})", lib->path, r);
  }
  lib->set_log_callback(impl->ctx, freenect_log);
  lib->set_log_level(impl->ctx, FREENECT_LOG_ERROR);
  // the depth camera only: the motor and the microphones (which need a firmware upload) stay free
  lib->select_subdevices(impl->ctx, FREENECT_DEVICE_CAMERA);
  const int devices = lib->num_devices(impl->ctx);
  if (devices <= 0)
    return core::fail(core::ErrorCode::not_found,
                      "no Kinect found through libfreenect ({}): none on USB (is it plugged in, on its own power supply, and "
                      "readable by this user? udev rules for 045e:02ae)",
                      lib->path);
  if (options.device_index >= devices)
    return core::fail(core::ErrorCode::not_found, "no Kinect #{} found through libfreenect: {} device{} found (#0{})", options.device_index,
                      devices, devices == 1 ? "" : "s", devices == 1 ? "" : fmt::format("..#{}", devices - 1));
  if (const int r = lib->open_device(impl->ctx, &impl->dev, options.device_index); r < 0 || !impl->dev) {
    impl->dev = nullptr;
    return core::fail(core::ErrorCode::device_error,
                      "cannot open Kinect #{} through libfreenect (error {}): in use by another program, or no permission to the USB device",
                      options.device_index, r);
  }
  // a device's own millimetres (its calibration, read over USB) where the library has them; a
  // replay always takes the raw 11-bit frames fakenect stores and converts with the recording's
  // calibration, so every fakenect version replays the same depth
  freenect_frame_mode mm{}, raw{};
  const int modes = lib->get_depth_mode_count();
  for (int i = 0; i < modes; ++i) {
    const freenect_frame_mode m = lib->get_depth_mode(i);
    if (!m.is_valid || m.resolution != FREENECT_RESOLUTION_MEDIUM || m.width != kWidth || m.height != kHeight ||
        m.bytes != int(kFrameBytes))
      continue;
    if (m.depth_format == FREENECT_DEPTH_MM) mm = m;
    if (m.depth_format == FREENECT_DEPTH_11BIT) raw = m;
  }
  impl->mm_mode = mm.is_valid && !lib->replay;
  if (!impl->mm_mode && !raw.is_valid)
    return core::fail(core::ErrorCode::unsupported, "Kinect #{} through {}: no 640x480 depth mode in mm or 11-bit", options.device_index,
                      lib->path);
  if (!impl->mm_mode) impl->raw_to_mm = kinect_raw_to_mm_table(calibration);
  lib->set_user(impl->dev, impl.get());
  lib->set_depth_callback(impl->dev, &Impl::on_depth);
  if (lib->set_depth_mode(impl->dev, impl->mm_mode ? mm : raw) < 0 || lib->start_depth(impl->dev) < 0)
    return core::fail(core::ErrorCode::device_error, "Kinect #{} through libfreenect: the depth stream does not start",
                      options.device_index);
  impl->depth_started = true;
  impl->what = lib->replay ? fmt::format("fakenect replay of {} ({} depth frames, 11-bit converted to mm)",
                                         core::name_sanitize(replay_folder.string()), impl->replay_frames)
                           : fmt::format("Kinect #{} through libfreenect ({})", options.device_index,
                                         impl->mm_mode ? "depth in mm" : "11-bit depth converted to mm with reference calibration");
  if (!lib->replay && !impl->mm_mode)
    core::log_warn("{}: libfreenect offers no millimetre mode; depth uses the reference calibration", impl->what);
  impl->thread = std::thread([p = impl.get()] { p->run(); });
  return std::unique_ptr<FreenectSource>(new FreenectSource(std::move(impl)));
}

core::Result<std::size_t> FreenectSource::poll(double now_s, std::vector<bodytrack::DepthFrame>& out) {
  auto& I = *impl_;
  std::deque<Impl::Arrived> ready;
  bool lost = false;
  std::string reason;
  {
    std::lock_guard lock(I.mutex);
    ready.swap(I.queue);
    lost = I.lost;
    reason = I.lost_reason;
  }
  const auto now = Clock::now();
  for (auto& a : ready) {
    // back-dated by its real age, then kept in order and not after now
    const double age_s = std::chrono::duration<double>(now - a.at).count();
    double t = std::min(now_s, std::max(now_s - age_s, I.last_time_s));
    I.last_time_s = t;
    a.frame.time_s = t;
    out.push_back(std::move(a.frame));
  }
  // the frames from before the loss are in `out`, then the error: a reader sees both at once, and
  // the reason is the one it reports (not a bare "disconnected" from connected())
  if (lost) return core::fail(core::ErrorCode::device_error, "{}", reason);
  return ready.size();
}

bool FreenectSource::connected() const {
  std::lock_guard lock(impl_->mutex);
  return !impl_->lost;
}

bool FreenectSource::finished() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->ended && impl_->queue.empty();
}

std::string FreenectSource::describe() const { return impl_->what; }
bool FreenectSource::replay() const { return impl_->lib->replay; }

std::uint64_t FreenectSource::frames_received() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->received;
}

std::uint64_t FreenectSource::frames_dropped() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->dropped;
}

core::Status fakenect_write(const std::filesystem::path& folder, std::span<const bodytrack::DepthFrame> frames,
                            const KinectDepthCalibration& calibration) {
  if (frames.empty()) return core::fail(core::ErrorCode::invalid_argument, "{}: no depth frames to write", folder.string());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& f = frames[k];
    if (f.width() != kWidth || f.height() != kHeight || f.mm.size() != kPixels)
      return core::fail(core::ErrorCode::invalid_argument, "{}: frame {} is {}x{} ({} pixels); fakenect replays 640x480 only",
                        folder.string(), k, f.width(), f.height(), f.mm.size());
    if (!std::isfinite(f.time_s) || (k > 0 && f.time_s < frames[k - 1].time_s))
      return core::fail(core::ErrorCode::invalid_argument, "{}: frame {} time {} is before the frame ahead of it", folder.string(), k,
                        f.time_s);
  }
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (!std::filesystem::is_directory(folder, ec))
    return core::fail(core::ErrorCode::io_error, "{}: cannot make the folder{}", folder.string(), ec ? ": " + ec.message() : "");
  const auto table = kinect_raw_to_mm_table(calibration);
  std::vector<std::uint16_t> to_raw(std::size_t(std::numeric_limits<std::uint16_t>::max()) + 1);  // mm -> raw, once
  for (std::size_t mm = 0; mm < to_raw.size(); ++mm) to_raw[mm] = kinect_mm_to_raw(table, std::uint16_t(mm));
  // names carry time from 1 s (fakenect sleeps only the differences, and skips the pacing while
  // the previous time reads 0) and the frame number as the device timestamp (unique names)
  const double t0 = frames.front().time_s;
  std::string index;
  const std::string header = fmt::format("P5 {} {} 65535\n", kWidth, kHeight);
  std::string bytes;
  std::vector<std::uint16_t> raw(kPixels);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    for (std::size_t i = 0; i < kPixels; ++i) raw[i] = to_raw[frames[k].mm[i]];
    bytes.assign(header);
    bytes.append(reinterpret_cast<const char*>(raw.data()), kFrameBytes);
    const std::string name = pgm_name(1.0 + (frames[k].time_s - t0), unsigned(k));
    ENGINE_TRY_STATUS(core::write_file_atomic(folder / name, bytes));
    index += name + "\n";
  }
  nlohmann::json device = {{"reg_info",
                            {{"pad_info", {{"start_lines", 0}, {"end_lines", 0}, {"cropping_lines", 0}}},
                             {"zero_plane_info",
                              {{"dcmos_emitter_distance", calibration.dcmos_emitter_distance_cm},
                               {"dcmos_rcmos_distance", 2.3},
                               {"reference_distance", calibration.reference_distance_mm},
                               {"reference_pixel_size", calibration.reference_pixel_size_mm}}}}},
                           {"const_shift", calibration.const_shift}};
  ENGINE_TRY_STATUS(core::write_file_atomic(folder / "device.json", device.dump(2) + "\n"));
  return core::write_file_atomic(folder / "INDEX.txt", index);
}

}  // namespace engine::input
