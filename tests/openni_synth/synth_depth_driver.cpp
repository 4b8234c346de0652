// A synthetic OpenNI2 device driver for tests (../shared/TOOLCHAIN.md section 6): one device,
// "synth://depth", streaming a 320x240 DEPTH_1_MM ramp with a moving square at 30 fps and the
// properties the OniFile recorder and player need (video mode, stride, cropping, mirroring, FOV,
// min/max). SYNTH_DEPTH_DISCONNECT_AFTER=N makes the device disappear after N frames, so tests can
// pull the cable. Built only against Debian's Driver/OniDriverAPI.h; loaded from a private folder.

#define XN_NEW(T, ...) new T(__VA_ARGS__)
#define XN_DELETE(p) delete (p)
#include <Driver/OniDriverAPI.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace {

constexpr int kW = 320, kH = 240, kFps = 30;

OniDeviceInfo device_info() {
  OniDeviceInfo info{};
  std::strncpy(info.uri, "synth://depth", ONI_MAX_STR - 1);
  std::strncpy(info.vendor, "mosearch tests", ONI_MAX_STR - 1);
  std::strncpy(info.name, "Synthetic depth", ONI_MAX_STR - 1);
  info.usbVendorId = 0x1234;
  info.usbProductId = 0x5678;
  return info;
}

class SynthStream : public oni::driver::StreamBase {
 public:
  explicit SynthStream(std::atomic<int>* frames_left) : frames_left_(frames_left) {}
  ~SynthStream() override { stop(); }

  OniStatus start() override {
    running_ = true;
    thread_ = std::thread([this] { run(); });
    return ONI_STATUS_OK;
  }
  void stop() override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }

  OniStatus getProperty(int id, void* data, int* size) override {
    auto put = [&](const void* v, int n) {
      if (*size < n) return ONI_STATUS_BAD_PARAMETER;
      std::memcpy(data, v, std::size_t(n));
      *size = n;
      return ONI_STATUS_OK;
    };
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE: {
        OniVideoMode m{ONI_PIXEL_FORMAT_DEPTH_1_MM, kW, kH, kFps};
        return put(&m, sizeof(m));
      }
      case ONI_STREAM_PROPERTY_STRIDE: {
        int s = kW * 2;
        return put(&s, sizeof(s));
      }
      case ONI_STREAM_PROPERTY_CROPPING: {
        OniCropping c{0, 0, 0, kW, kH};
        return put(&c, sizeof(c));
      }
      case ONI_STREAM_PROPERTY_MIRRORING: {
        OniBool m = FALSE;
        return put(&m, sizeof(m));
      }
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV: {
        float f = 1.0144686f;  // 58.1 degrees, a Kinect v1's
        return put(&f, sizeof(f));
      }
      case ONI_STREAM_PROPERTY_VERTICAL_FOV: {
        float f = 0.7898090f;
        return put(&f, sizeof(f));
      }
      case ONI_STREAM_PROPERTY_MAX_VALUE: {
        int v = 10000;
        return put(&v, sizeof(v));
      }
      case ONI_STREAM_PROPERTY_MIN_VALUE: {
        int v = 0;
        return put(&v, sizeof(v));
      }
      default: return ONI_STATUS_NOT_SUPPORTED;
    }
  }
  OniBool isPropertySupported(int id) override {
    return id == ONI_STREAM_PROPERTY_VIDEO_MODE || id == ONI_STREAM_PROPERTY_STRIDE || id == ONI_STREAM_PROPERTY_CROPPING ||
           id == ONI_STREAM_PROPERTY_MIRRORING || id == ONI_STREAM_PROPERTY_HORIZONTAL_FOV ||
           id == ONI_STREAM_PROPERTY_VERTICAL_FOV || id == ONI_STREAM_PROPERTY_MAX_VALUE || id == ONI_STREAM_PROPERTY_MIN_VALUE;
  }

 private:
  void run() {
    int index = 0;
    auto next = std::chrono::steady_clock::now();
    while (running_) {
      if (frames_left_->load() == 0) break;  // unplugged
      if (frames_left_->load() > 0) --*frames_left_;
      OniFrame* f = getServices().acquireFrame();
      if (!f) break;
      auto* px = static_cast<OniDepthPixel*>(f->data);
      int cx = 40 + (index * 4) % (kW - 80);
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          bool square = x >= cx && x < cx + 40 && y >= 100 && y < 140;
          px[y * kW + x] = OniDepthPixel(square ? 1500 : 2000 + 10 * y);
        }
      f->dataSize = kW * kH * 2;
      f->frameIndex = ++index;
      f->timestamp = std::uint64_t(index) * 1000000ull / kFps;
      f->videoMode = OniVideoMode{ONI_PIXEL_FORMAT_DEPTH_1_MM, kW, kH, kFps};
      f->width = kW;
      f->height = kH;
      f->cropOriginX = f->cropOriginY = 0;
      f->croppingEnabled = FALSE;
      f->stride = kW * 2;
      f->sensorType = ONI_SENSOR_DEPTH;
      raiseNewFrame(f);
      getServices().releaseFrame(f);
      next += std::chrono::microseconds(1000000 / kFps);
      std::this_thread::sleep_until(next);
    }
  }
  std::atomic<int>* frames_left_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

class SynthDevice : public oni::driver::DeviceBase {
 public:
  explicit SynthDevice(std::atomic<int>* frames_left) : frames_left_(frames_left) {
    modes_[0] = OniVideoMode{ONI_PIXEL_FORMAT_DEPTH_1_MM, kW, kH, kFps};
    sensors_[0].sensorType = ONI_SENSOR_DEPTH;
    sensors_[0].numSupportedVideoModes = 1;
    sensors_[0].pSupportedVideoModes = modes_;
  }
  OniStatus getSensorInfoList(OniSensorInfo** infos, int* n) override {
    *infos = sensors_;
    *n = 1;
    return ONI_STATUS_OK;
  }
  oni::driver::StreamBase* createStream(OniSensorType type) override {
    return type == ONI_SENSOR_DEPTH ? new SynthStream(frames_left_) : nullptr;
  }
  void destroyStream(oni::driver::StreamBase* s) override { delete s; }

 private:
  std::atomic<int>* frames_left_;
  OniVideoMode modes_[1];
  OniSensorInfo sensors_[1];
};

class SynthDriver : public oni::driver::DriverBase {
 public:
  explicit SynthDriver(OniDriverServices* s) : DriverBase(s) {}
  OniStatus initialize(oni::driver::DeviceConnectedCallback c, oni::driver::DeviceDisconnectedCallback d,
                       oni::driver::DeviceStateChangedCallback st, void* cookie) override {
    DriverBase::initialize(c, d, st, cookie);
    const char* env = std::getenv("SYNTH_DEPTH_DISCONNECT_AFTER");
    frames_left_ = env ? std::atoi(env) : -1;
    info_ = device_info();
    deviceConnected(&info_);
    watcher_ = std::thread([this] {
      while (!quit_) {
        if (frames_left_.load() == 0 && !announced_) {
          announced_ = true;
          deviceDisconnected(&info_);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
    return ONI_STATUS_OK;
  }
  oni::driver::DeviceBase* deviceOpen(const char* uri, const char*) override {
    if (std::strcmp(uri, info_.uri) != 0 || frames_left_.load() == 0) return nullptr;
    return new SynthDevice(&frames_left_);
  }
  void deviceClose(oni::driver::DeviceBase* d) override { delete d; }
  OniStatus tryDevice(const char* uri) override { return std::strcmp(uri, info_.uri) == 0 ? ONI_STATUS_OK : ONI_STATUS_ERROR; }
  void shutdown() override {
    quit_ = true;
    if (watcher_.joinable()) watcher_.join();
  }

 private:
  OniDeviceInfo info_{};
  std::atomic<int> frames_left_{-1};
  std::atomic<bool> quit_{false}, announced_{false};
  std::thread watcher_;
};

}  // namespace

ONI_EXPORT_DRIVER(SynthDriver)
