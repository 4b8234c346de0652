#include <engine/input/openni_source.hpp>

#include <engine/core/log.hpp>

#include <OpenNI.h>

#include <dlfcn.h>

#include <atomic>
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

// NiTE2 is proprietary and not in Debian: look for it at run time only, and say once when absent.
bool find_nite() {
  static const bool found = [] {
    void* h = dlopen("libNiTE2.so", RTLD_LAZY | RTLD_LOCAL);
    if (!h) {
      core::log_warn("no skeleton tracker: NiTE2 (libNiTE2.so) is not installed, so OpenNI2 devices give depth but no bodies; "
                     "use --stream or --simulate for body input");
      return false;
    }
    dlclose(h);
    core::log_warn("NiTE2 found, but this build has no NiTE2 user-tracker binding yet: depth only");
    return true;
  }();
  return found;
}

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

}  // namespace

struct OpenNiSource::Impl {
  openni::Device device;
  openni::VideoStream depth;
  std::unique_ptr<Listener> listener;
  std::string uri, name;
  bool is_file = false, ended = false;
  std::uint64_t frames = 0;
  int width = 0, height = 0;
  std::uint16_t centre = 0;
  bool nite = false;
  ~Impl() {
    if (listener) {
      openni::OpenNI::removeDeviceConnectedListener(listener.get());
      openni::OpenNI::removeDeviceDisconnectedListener(listener.get());
    }
    depth.stop();
    depth.destroy();
    device.close();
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

OpenNiSource::OpenNiSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OpenNiSource::~OpenNiSource() = default;

core::Result<std::unique_ptr<OpenNiSource>> OpenNiSource::open(const std::string& uri) {
  ENGINE_TRY_STATUS(ensure_openni());
  auto impl = std::make_unique<Impl>();
  impl->is_file = uri.size() > 4 && uri.compare(uri.size() - 4, 4, ".oni") == 0;
  const char* target = uri.empty() ? openni::ANY_DEVICE : uri.c_str();
  if (impl->device.open(target) != openni::STATUS_OK) {
    auto devices = openni_devices();
    std::string seen = devices && !devices->empty() ? "" : "none";
    if (devices)
      for (const auto& d : *devices) seen += (seen.empty() ? "" : ", ") + d.uri;
    return core::fail(core::ErrorCode::device_error, "cannot open OpenNI2 device '{}': {} (devices: {})", uri.empty() ? "any" : uri,
                      openni::OpenNI::getExtendedError(), seen);
  }
  impl->uri = impl->device.getDeviceInfo().getUri();
  impl->name = impl->device.getDeviceInfo().getName();
  if (impl->depth.create(impl->device, openni::SENSOR_DEPTH) != openni::STATUS_OK || impl->depth.start() != openni::STATUS_OK)
    return core::fail(core::ErrorCode::device_error, "{}: no depth stream: {}", impl->uri, openni::OpenNI::getExtendedError());
  if (impl->is_file && impl->device.getPlaybackControl()) {
    impl->device.getPlaybackControl()->setSpeed(-1);  // manual: every frame, in order (TOOLCHAIN.md 6)
    impl->device.getPlaybackControl()->setRepeatEnabled(false);
  }
  impl->listener = std::make_unique<Listener>(impl->uri);
  openni::OpenNI::addDeviceConnectedListener(impl->listener.get());
  openni::OpenNI::addDeviceDisconnectedListener(impl->listener.get());
  impl->nite = find_nite();
  return std::unique_ptr<OpenNiSource>(new OpenNiSource(std::move(impl)));
}

core::Result<std::size_t> OpenNiSource::poll(double, std::vector<anim::BodyFrame>&) {
  auto& I = *impl_;
  if (!I.listener->connected) return core::fail(core::ErrorCode::device_error, "OpenNI2 device {} disconnected", I.uri);
  if (I.ended) return std::size_t(0);
  // read what is there without blocking (readFrame blocks forever at the end of a recording)
  for (int k = 0; k < 8; ++k) {
    openni::VideoStream* streams[] = {&I.depth};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, 0) != openni::STATUS_OK) {
      if (I.is_file && I.frames > 0) {
        // a recording with nothing left
        auto* pc = I.device.getPlaybackControl();
        if (pc && int(I.frames) >= pc->getNumberOfFrames(I.depth)) I.ended = true;
      }
      break;
    }
    openni::VideoFrameRef f;
    if (I.depth.readFrame(&f) != openni::STATUS_OK) break;
    ++I.frames;
    I.width = f.getWidth();
    I.height = f.getHeight();
    const auto* px = static_cast<const openni::DepthPixel*>(f.getData());
    if (px && I.width > 0 && I.height > 0)
      I.centre = px[(I.height / 2) * (f.getStrideInBytes() / int(sizeof(openni::DepthPixel))) + I.width / 2];
  }
  return std::size_t(0);  // depth only: bodies need NiTE2
}

bool OpenNiSource::connected() const { return impl_->listener->connected; }
bool OpenNiSource::finished() const { return impl_->ended; }
std::string OpenNiSource::describe() const { return "OpenNI2 " + impl_->name + " (" + impl_->uri + ")"; }
std::uint64_t OpenNiSource::depth_frames() const { return impl_->frames; }
int OpenNiSource::depth_width() const { return impl_->width; }
int OpenNiSource::depth_height() const { return impl_->height; }
std::uint16_t OpenNiSource::last_centre_depth_mm() const { return impl_->centre; }
bool OpenNiSource::has_skeleton_tracker() const { return impl_->nite; }

}  // namespace engine::input
