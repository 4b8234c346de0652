#include <engine/input/openni_source.hpp>

#include <engine/core/fs.hpp>

#include <engine/core/log.hpp>

#include <OpenNI.h>

#include "nite_abi.hpp"
#include <engine/input/oni_check.hpp>
#include <engine/core/text.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <mutex>

namespace engine::input {
namespace {

std::mutex g_init_mutex;
bool g_initialised = false;

core::Status ensure_openni() {
  std::lock_guard lock(g_init_mutex);
  if (g_initialised) return {};
  if (openni::OpenNI::initialize() != openni::STATUS_OK)
    return core::fail(core::ErrorCode::device_error, "OpenNI2 initialisation failed: {}", openni::OpenNI::getExtendedError());
  g_initialised = true;
  return {};
}

// NiTE2 is proprietary and not in Debian: it is looked for at run time only, and its absence is
// said once. Loaded symbols stay for the process (NiTE is initialised once, like OpenNI).
struct Nite {
  void* lib = nullptr;
  nite_abi::FnInitialize initialize = nullptr;
  nite_abi::FnInitTrackerByDevice init_tracker = nullptr;
  nite_abi::FnShutdownTracker shutdown_tracker = nullptr;
  nite_abi::FnStartSkeleton start_skeleton = nullptr;
  nite_abi::FnReadFrame read_frame = nullptr;
  nite_abi::FnReleaseFrame release_frame = nullptr;
  bool ready = false;
  std::string missing;  ///< why it is not ready (said where it matters: the caller knows what follows)
};

Nite& nite_library() {
  static Nite nite = [] {
    Nite n;
    n.lib = dlopen("libNiTE2.so", RTLD_NOW | RTLD_LOCAL);
    if (!n.lib) {
      n.missing = "libNiTE2.so is not installed";
      return n;
    }
    auto sym = [&](const char* name) { return dlsym(n.lib, name); };
    n.initialize = reinterpret_cast<nite_abi::FnInitialize>(sym("niteInitialize"));
    n.init_tracker = reinterpret_cast<nite_abi::FnInitTrackerByDevice>(sym("niteInitializeUserTrackerByDevice"));
    n.shutdown_tracker = reinterpret_cast<nite_abi::FnShutdownTracker>(sym("niteShutdownUserTracker"));
    n.start_skeleton = reinterpret_cast<nite_abi::FnStartSkeleton>(sym("niteStartSkeletonTracking"));
    n.read_frame = reinterpret_cast<nite_abi::FnReadFrame>(sym("niteReadUserTrackerFrame"));
    n.release_frame = reinterpret_cast<nite_abi::FnReleaseFrame>(sym("niteUserTrackerFrameRelease"));
    if (!n.initialize || !n.init_tracker || !n.shutdown_tracker || !n.start_skeleton || !n.read_frame || !n.release_frame) {
      n.missing = "libNiTE2.so lacks the user-tracker functions";
      return n;
    }
    if (n.initialize() != 0) {
      n.missing = "NiTE2 failed to initialise";
      return n;
    }
    n.ready = true;
    core::log_info("NiTE2 user tracker loaded: bodies from the sensor");
    return n;
  }();
  return nite;
}

Nite* find_nite() {
  Nite& n = nite_library();
  return n.ready ? &n : nullptr;
}

// Why find_nite() gives nothing.
const std::string& nite_missing() { return nite_library().missing; }

class Listener : public openni::OpenNI::DeviceConnectedListener, public openni::OpenNI::DeviceDisconnectedListener {
 public:
  explicit Listener(std::string uri) : uri_(std::move(uri)) {}
  void onDeviceConnected(const openni::DeviceInfo* info) override {
    if (uri_ == info->getUri()) connected = true;
  }
  void onDeviceDisconnected(const openni::DeviceInfo* info) override {
    if (uri_ == info->getUri()) {
      connected = false;
      core::log_warn("OpenNI2 device {} disconnected", uri_);
    }
  }
  std::atomic<bool> connected{true};

 private:
  std::string uri_;
};

// OpenNI's reason for the last failure on one short line (its file driver's spans lines, with
// tabs), or a word that there is none.
std::string openni_reason() {
  std::string why;
  for (const char* c = openni::OpenNI::getExtendedError(); c && *c; ++c) {
    const bool space = *c == '\n' || *c == '\r' || *c == '\t' || *c == ' ';
    if (!space) why += *c;
    else if (!why.empty() && why.back() != ' ') why += ' ';
  }
  while (!why.empty() && why.back() == ' ') why.pop_back();
  return why.empty() ? std::string("OpenNI2 gives no reason") : core::excerpt(why, 300);
}
}  // namespace

namespace {

// OpenNI2's file driver crashes (SIGSEGV) on a recording whose path holds any byte past ASCII
// (`ü.oni`, a Latin-1 folder name), whatever the file holds: such a recording is opened, and
// checked, through an ASCII link to it in a folder of its own, removed when the source closes.
struct AsciiAlias {
  std::filesystem::path dir;
  ~AsciiAlias() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

bool ascii_only(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x80; });
}

core::Result<std::filesystem::path> make_ascii_alias(const std::string& path, AsciiAlias& alias) {
  std::error_code ec;
  const auto target = std::filesystem::absolute(path, ec);
  if (ec) return core::fail(core::ErrorCode::io_error, "{}: {}", path, ec.message());
  std::string base = std::filesystem::temp_directory_path(ec).string();
  if (ec || !ascii_only(base)) base = "/tmp";
  std::string templ = base + "/engine_oni_XXXXXX";
  if (!::mkdtemp(templ.data()))
    return core::fail(core::ErrorCode::io_error, "{}: cannot make a folder for an ASCII link to the recording in {}: {}", path, base,
                      std::strerror(errno));
  alias.dir = templ;
  const auto link = alias.dir / "recording.oni";
  std::filesystem::create_symlink(target, link, ec);
  if (ec) return core::fail(core::ErrorCode::io_error, "{}: cannot link it from {}: {}", path, link.string(), ec.message());
  return link;
}

// `text` with every `from` replaced by `to` (a message about the link, told about the recording)
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; !from.empty() && (at = text.find(from, at)) != std::string::npos; at += to.size()) text.replace(at, from.size(), to);
  return text;
}

}  // namespace

struct OpenNiSource::Impl {
  AsciiAlias alias;  // first: removed after the device that reads through it has closed
  openni::Device device;
  openni::VideoStream depth;
  std::unique_ptr<Listener> listener;
  std::string uri, name;
  bool is_file = false, ended = false;
  std::uint64_t frames = 0;
  int width = 0, height = 0;
  std::uint16_t centre = 0;
  Nite* nite = nullptr;
  nite_abi::TrackerHandle tracker = nullptr;
  std::uint64_t bodies = 0;
  std::size_t keep_max = 0;                  // OpenNiOptions::keep_depth
  std::deque<bodytrack::DepthFrame> kept;
  float hfov = 0.0f, vfov = 0.0f;            // radians, as the stream reports them
  bool warned_format = false;
  bool warned_size = false;
  int empty_waits = 0;  // a recording's waits in a row that brought no frame
  ~Impl() {
    if (tracker) nite->shutdown_tracker(tracker);
    if (listener) {
      openni::OpenNI::removeDeviceConnectedListener(listener.get());
      openni::OpenNI::removeDeviceDisconnectedListener(listener.get());
    }
    depth.stop();
    if (is_file) {
      // OniFile's player thread (PlayerDevice::MainLoop) walks the driver's stream list without a
      // lock, and destroying a stream first edits that list and frees the stream: a player thread
      // preempted mid-walk then reads freed memory (SIGSEGV in libOniFile under load). Closing the
      // device first joins that thread; OpenNI2 then destroys only its own side of the stream (it
      // skips the driver call once the device handle is gone; the player's stream object is left).
      device.close();
      depth.destroy();
    } else {
      depth.destroy();  // live drivers must stop and free their stream threads before the device goes
      device.close();
    }
  }
};

core::Result<std::vector<OpenNiDeviceInfo>> openni_devices() {
  ENGINE_TRY_STATUS(ensure_openni());
  openni::Array<openni::DeviceInfo> list;
  openni::OpenNI::enumerateDevices(&list);
  std::vector<OpenNiDeviceInfo> out;
  for (int i = 0; i < list.getSize(); ++i) out.push_back({list[i].getUri(), list[i].getName(), list[i].getVendor()});
  return out;
}

// A depth frame in mm for take_depth: 1 mm and 100 um pixels (the formats OpenNI2's depth
// drivers and recordings use) are converted, others skipped with one warning.
static void keep_depth_frame(OpenNiSource::Impl& I, const openni::VideoFrameRef& f, const openni::DepthPixel* px) {
  const auto format = f.getVideoMode().getPixelFormat();
  if (format != openni::PIXEL_FORMAT_DEPTH_1_MM && format != openni::PIXEL_FORMAT_DEPTH_100_UM) {
    if (!I.warned_format) core::log_warn("{}: depth pixel format {} is not in mm or 100 um; its frames are not tracked", I.uri, int(format));
    I.warned_format = true;
    return;
  }
  bodytrack::DepthFrame d;
  d.time_s = double(f.getTimestamp()) * 1e-6;
  // the stream's fields of view where it reports them (the Kinect v1 / PS1080 values otherwise)
  const bool fov_ok = std::isfinite(I.hfov) && std::isfinite(I.vfov) && I.hfov > 0.1f && I.hfov < 3.0f && I.vfov > 0.1f && I.vfov < 3.0f;
  d.intrinsics = fov_ok ? bodytrack::DepthIntrinsics::from_fov(I.width, I.height, I.hfov, I.vfov)
                        : bodytrack::DepthIntrinsics::kinect_v1(I.width, I.height);
  d.mm.resize(std::size_t(I.width) * std::size_t(I.height));
  const int stride = f.getStrideInBytes() / int(sizeof(openni::DepthPixel));
  const bool tenths = format == openni::PIXEL_FORMAT_DEPTH_100_UM;
  for (int y = 0; y < I.height; ++y)
    for (int x = 0; x < I.width; ++x) {
      const std::uint16_t v = px[std::size_t(y) * std::size_t(stride) + std::size_t(x)];
      d.mm[std::size_t(y) * std::size_t(I.width) + std::size_t(x)] = tenths ? std::uint16_t((v + 5) / 10) : v;
    }
  I.kept.push_back(std::move(d));
  if (I.kept.size() > I.keep_max) I.kept.pop_front();  // a live device: the newest frames matter
}

OpenNiSource::OpenNiSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OpenNiSource::~OpenNiSource() = default;

bool openni_nite_available() { return find_nite() != nullptr; }

core::Result<std::unique_ptr<OpenNiSource>> OpenNiSource::open(const std::string& uri, const OpenNiOptions& options) {
  ENGINE_TRY_STATUS(ensure_openni());
  auto impl = std::make_unique<Impl>();
  // a recording: a URI ending in .oni (any case), or any path that names something on disk
  // (OpenNI's file driver opens a file whatever its name, so a damaged one named .rec or .ONI
  // must get the same checks)
  auto lower = uri;
  for (auto& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
  std::error_code exists_ec;
  impl->is_file = (lower.size() > 4 && lower.compare(lower.size() - 4, 4, ".oni") == 0) ||
                  (uri.find("://") == std::string::npos && !uri.empty() && std::filesystem::exists(uri, exists_ec));
  // OpenNI opens a recording itself: a folder, a FIFO or a device named like one would hang or
  // crash its file driver, so what is not a regular file is refused first (a URI is not a path)
  std::string opened = uri;  // what OpenNI is given: the recording, or an ASCII link to it
  if (impl->is_file) {
    ENGINE_TRY_STATUS(core::check_regular_file(uri));
    ENGINE_TRY_STATUS(oni_check(uri));
    if (!ascii_only(uri)) {
      ENGINE_TRY(link, make_ascii_alias(uri, impl->alias));
      opened = link.string();
    }
    if (auto st = oni_probe(opened); !st) return core::fail(st.error().code, "{}", replaced(st.error().message, opened, uri));
  }
  const char* target = uri.empty() ? openni::ANY_DEVICE : opened.c_str();
  if (impl->device.open(target) != openni::STATUS_OK) {
    const std::string why = openni_reason();
    if (impl->is_file)
      return core::fail(core::ErrorCode::device_error, "{}: OpenNI2's file driver cannot open the recording: {}", uri, why);
    auto devices = openni_devices();
    std::string seen = devices && !devices->empty() ? "" : "none";
    if (devices)
      for (const auto& d : *devices) seen += (seen.empty() ? "" : ", ") + d.uri;
    return core::fail(core::ErrorCode::device_error, "cannot open OpenNI2 device '{}': {} (devices: {})", uri.empty() ? "any" : uri,
                      why, seen);
  }
  impl->uri = opened == uri ? std::string(impl->device.getDeviceInfo().getUri()) : uri;  // the recording, not its link
  impl->name = impl->device.getDeviceInfo().getName();
  if (impl->depth.create(impl->device, openni::SENSOR_DEPTH) != openni::STATUS_OK || impl->depth.start() != openni::STATUS_OK)
    return core::fail(core::ErrorCode::device_error, "{}: no depth stream: {}", impl->uri, openni_reason());
  if (impl->is_file && impl->device.getPlaybackControl()) {
    impl->device.getPlaybackControl()->setSpeed(-1);  // manual: every frame, in order (TOOLCHAIN.md 6)
    impl->device.getPlaybackControl()->setRepeatEnabled(false);
  }
  impl->keep_max = options.keep_depth;
  impl->hfov = impl->depth.getHorizontalFieldOfView();
  impl->vfov = impl->depth.getVerticalFieldOfView();
  impl->listener = std::make_unique<Listener>(impl->uri);
  openni::OpenNI::addDeviceConnectedListener(impl->listener.get());
  openni::OpenNI::addDeviceDisconnectedListener(impl->listener.get());
  impl->nite = options.nite ? find_nite() : nullptr;
  if (options.nite && !impl->nite) {
    static std::once_flag said;  // once per process, as the library is looked for once
    std::call_once(said, [&] { core::log_warn("{}: NiTE2 unavailable ({}): depth only, no bodies", impl->uri, nite_missing()); });
  }
  if (impl->nite && impl->nite->init_tracker(impl->device._getHandle(), &impl->tracker) != 0) {
    core::log_warn("NiTE2 could not start a user tracker on {}; depth only", impl->uri);
    impl->tracker = nullptr;
  }
  return std::unique_ptr<OpenNiSource>(new OpenNiSource(std::move(impl)));
}

core::Result<std::size_t> OpenNiSource::poll(double now_s, std::vector<anim::BodyFrame>& out) {
  auto& I = *impl_;
  if (!I.listener->connected) return core::fail(core::ErrorCode::device_error, "OpenNI2 device {} disconnected", I.uri);
  if (I.ended) return std::size_t(0);
  // read what is there (readFrame blocks forever at the end of a recording). A live device is
  // polled without blocking. A recording plays in manual mode, where every wait asks the file
  // driver for the next frame: asking again while a frame is on its way makes the driver deliver
  // two in a row and OpenNI2 keep only the second (a lost frame on a loaded machine), so a
  // recording waits for each frame it asked for, up to kRecordingWaitMs (reached only at its end).
  constexpr int kRecordingWaitMs = 200, kRecordingStallWaits = 25;  // 5 s with no frame: far beyond a loaded machine's stall
  for (int k = 0; k < 8; ++k) {
    if (I.keep_max > 0 && I.is_file && I.kept.size() >= I.keep_max) break;  // read no further ahead than kept
    openni::VideoStream* streams[] = {&I.depth};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, I.is_file ? kRecordingWaitMs : 0) != openni::STATUS_OK) {
      if (I.is_file) {
        // a recording with nothing left; or one whose driver stopped delivering before the count
        // its header gives (a damaged record in the middle: every later wait times out), which
        // ends after kRecordingStallWaits waits in a row with no frame, once, with a warning
        auto* pc = I.device.getPlaybackControl();
        const int count = pc ? pc->getNumberOfFrames(I.depth) : 0;
        if (I.frames > 0 && int(I.frames) >= count) {
          I.ended = true;
        } else if (++I.empty_waits >= kRecordingStallWaits) {
          I.ended = true;
          core::log_warn("{}: the recording stops after {} of its {} depth frames: the rest cannot be read (a damaged record?)", I.uri,
                         I.frames, count);
        }
      }
      break;
    }
    I.empty_waits = 0;
    openni::VideoFrameRef f;
    if (I.depth.readFrame(&f) != openni::STATUS_OK) break;
    ++I.frames;
    I.width = f.getWidth();
    I.height = f.getHeight();
    const auto* px = static_cast<const openni::DepthPixel*>(f.getData());
    // a frame is read only as far as it holds bytes (a damaged recording can say otherwise)
    const long long need = (long long)f.getStrideInBytes() * (long long)I.height;
    if (px && (f.getStrideInBytes() < I.width * int(sizeof(openni::DepthPixel)) || need > f.getDataSize())) {
      if (!I.warned_size)
        core::log_warn("{}: a depth frame of {}x{} holds {} bytes, not {}; such frames are skipped", I.uri, I.width, I.height,
                       f.getDataSize(), need);
      I.warned_size = true;
      px = nullptr;
    }
    if (px && I.width > 0 && I.height > 0)
      I.centre = px[(I.height / 2) * (f.getStrideInBytes() / int(sizeof(openni::DepthPixel))) + I.width / 2];
    if (I.keep_max > 0 && px && I.width > 0 && I.height > 0) keep_depth_frame(I, f, px);
  }
  if (!I.tracker) return std::size_t(0);  // depth only: bodies need NiTE2
  // bodies: the first tracked user of the latest user-tracker frame, in metres
  nite_abi::UserTrackerFrame* frame = nullptr;
  if (I.nite->read_frame(I.tracker, &frame) != 0 || !frame) return std::size_t(0);
  std::size_t n = 0;
  for (int u = 0; u < frame->user_count; ++u) {
    const auto& user = frame->users[u];
    if (user.state & nite_abi::kUserNew) I.nite->start_skeleton(I.tracker, user.id);
    if (n > 0 || user.skeleton.state != nite_abi::kSkeletonTracked) continue;
    anim::BodyFrame b;
    b.time_s = now_s;
    for (int j = 0; j < nite_abi::kJointCount; ++j) {
      const auto& sj = user.skeleton.joints[j];
      b.positions[std::size_t(j)] = glm::vec3(sj.position.x, sj.position.y, sj.position.z) * 0.001f;
      b.confidence[std::size_t(j)] = std::clamp(sj.position_confidence, 0.0f, 1.0f);
    }
    out.push_back(b);
    ++n;
    ++I.bodies;
  }
  I.nite->release_frame(I.tracker, frame);
  return n;
}

bool OpenNiSource::connected() const { return impl_->listener->connected; }
bool OpenNiSource::finished() const { return impl_->ended; }
std::string OpenNiSource::describe() const { return "OpenNI2 " + impl_->name + " (" + impl_->uri + ")"; }
std::uint64_t OpenNiSource::depth_frames() const { return impl_->frames; }
int OpenNiSource::depth_width() const { return impl_->width; }
int OpenNiSource::depth_height() const { return impl_->height; }
std::uint16_t OpenNiSource::last_centre_depth_mm() const { return impl_->centre; }
bool OpenNiSource::has_skeleton_tracker() const { return impl_->tracker != nullptr; }
bool OpenNiSource::is_recording() const { return impl_->is_file; }

std::size_t OpenNiSource::take_depth(std::vector<bodytrack::DepthFrame>& out) {
  const std::size_t n = impl_->kept.size();
  for (auto& d : impl_->kept) out.push_back(std::move(d));
  impl_->kept.clear();
  return n;
}

core::Result<std::unique_ptr<OpenNiDepthSource>> OpenNiDepthSource::open(const std::string& uri) {
  OpenNiOptions options;
  options.nite = false;
  options.keep_depth = 4;
  ENGINE_TRY(sensor, OpenNiSource::open(uri, options));
  return std::unique_ptr<OpenNiDepthSource>(new OpenNiDepthSource(std::move(sensor)));
}

core::Result<std::size_t> OpenNiDepthSource::poll(double now_s, std::vector<bodytrack::DepthFrame>& out) {
  // a recording is read ahead only a few frames (pending_), then handed out as their time comes
  if (pending_.size() < 4) {
    no_bodies_.clear();
    auto polled = sensor_->poll(now_s, no_bodies_);
    if (!polled) return core::unexpected(polled.error());
    taken_.clear();
    sensor_->take_depth(taken_);
    if (!sensor_->is_recording() && !taken_.empty()) {
      // live: the newest frame is now, earlier ones back-dated by the device clock
      const double newest = taken_.back().time_s;
      for (auto& d : taken_) d.time_s = now_s - (newest - d.time_s);
    }
    for (auto& d : taken_) pending_.push_back(std::move(d));
  }
  std::size_t n = 0;
  while (!pending_.empty()) {
    auto& d = pending_.front();
    double t = d.time_s;
    if (sensor_->is_recording()) {
      if (!paced_) clock_offset_s_ = now_s - t, paced_ = true;  // the first frame plays at the first poll
      t += clock_offset_s_;
      if (t < last_time_s_) t = last_time_s_ + 1.0 / 30.0;  // a timestamp that goes back: one frame later
      if (t > now_s) break;  // not due yet
    }
    t = std::min(now_s, std::max(t, last_time_s_));
    last_time_s_ = t;
    d.time_s = t;
    out.push_back(std::move(d));
    pending_.pop_front();
    ++n;
  }
  return n;
}

core::Result<std::unique_ptr<BodySource>> openni_body_source(const std::string& uri, BodyTracking tracking,
                                                             const DepthTrackerFactory& make_tracker) {
  auto with_depth_tracker = [&]() -> core::Result<std::unique_ptr<BodySource>> {
    if (!make_tracker) return core::fail(core::ErrorCode::invalid_argument, "{}: no depth tracker was given", uri.empty() ? "OpenNI2" : uri);
    ENGINE_TRY(track, make_tracker());
    ENGINE_TRY(depth, OpenNiDepthSource::open(uri));
    return std::unique_ptr<BodySource>(std::make_unique<TrackedBodySource>(std::move(depth), std::move(track)));
  };
  if (tracking == BodyTracking::depth) return with_depth_tracker();
  if (tracking == BodyTracking::nite && !openni_nite_available())
    return core::fail(core::ErrorCode::unsupported, "{}: NiTE2 was asked for, but {} (the depth tracker needs no NiTE2)",
                      uri.empty() ? "OpenNI2 (any device)" : uri, nite_missing());
  if (tracking == BodyTracking::nite || openni_nite_available()) {
    ENGINE_TRY(sensor, OpenNiSource::open(uri));
    if (sensor->has_skeleton_tracker()) return std::unique_ptr<BodySource>(std::move(sensor));
    if (tracking == BodyTracking::nite)
      return core::fail(core::ErrorCode::unsupported, "{}: NiTE2 was asked for, but it could not start a user tracker on this device",
                        sensor->describe());
  }
  auto tracked = with_depth_tracker();
  if (tracked) {
    if (!openni_nite_available()) core::log_info("{}: bodies from the engine's depth tracker ({})", (*tracked)->describe(), nite_missing());
    return tracked;
  }
  // automatic, and no tracker at all: the sensor still streams depth (as before the depth tracker)
  ENGINE_TRY(sensor, OpenNiSource::open(uri, OpenNiOptions{.nite = false}));
  core::log_warn("{}: depth only, no bodies: {}, and the depth tracker is not available either ({})", sensor->describe(),
                 openni_nite_available() ? "NiTE2 could not start a user tracker" : nite_missing(), tracked.error().message);
  return std::unique_ptr<BodySource>(std::move(sensor));
}

}  // namespace engine::input
