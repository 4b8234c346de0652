// SensorModel: file round trip, malformed files, the simulator with and without a model, and
// recovery of known parameters by sensor_model_fit; the shipped assets/sensors files.

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/anim/sensor_model.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstring>

using namespace engine;
using namespace engine::anim;

namespace engine::anim {
BodyStream kinect_simulate_reference(const Clip& clip, const BodyMapping& mapping, const KinectSimOptions& options);
}

namespace {

SensorModel sample_model() {
  SensorModel m;
  m.name = "test-model.1";
  m.fps = 15;
  m.placement = {1.15, 1.1, 0.2, 0.05, 0.1, 0.02, 0.03};
  for (std::size_t j = 0; j < kBodyJoints; ++j)
    m.joints[j] = {0.01 + 0.001 * double(j), 0.6, 0.1, 0.2, 0.05 * double(j % 3), 0.3, 0.4};
  m.body_loss_share = 0.02;
  m.body_loss_mean_s = 0.3;
  m.inferred_jitter_scale = 1.5;
  return m;
}

Clip load_clip(const std::string& name) {
  auto c = assets::bvh_load(test::source_dir() / "assets/motion/clips" / name);
  EXPECT_TRUE(c) << c.error().message;
  return *c;
}

std::string replace_line(std::string text, const std::string& key, const std::string& with) {
  auto at = text.find("\n" + key + " ");
  EXPECT_NE(at, std::string::npos) << key;
  auto end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + with + text.substr(end);
}

int line_of(const std::string& text, const std::string& key) {
  auto at = text.find("\n" + key + " ");
  return 2 + int(std::count(text.begin(), text.begin() + long(at), '\n'));
}

}  // namespace

TEST(SensorModel, RoundTripSaveLoad) {
  auto m = sample_model();
  auto path = test::temp_dir() / "m.sensor";
  ASSERT_TRUE(sensor_model_save(m, path));
  auto back = sensor_model_load(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->name, m.name);
  EXPECT_DOUBLE_EQ(back->fps, 15.0);
  EXPECT_DOUBLE_EQ(back->placement.shoulder_width_ratio, 1.15);
  EXPECT_DOUBLE_EQ(back->placement.hip_width_ratio, 1.1);
  EXPECT_DOUBLE_EQ(back->placement.hand_offset, 0.2);
  EXPECT_DOUBLE_EQ(back->placement.foot_offset, 0.05);
  EXPECT_DOUBLE_EQ(back->placement.head_offset, 0.1);
  EXPECT_DOUBLE_EQ(back->placement.neck_offset, 0.02);
  EXPECT_DOUBLE_EQ(back->placement.torso_offset, 0.03);
  EXPECT_DOUBLE_EQ(back->body_loss_share, 0.02);
  EXPECT_DOUBLE_EQ(back->body_loss_mean_s, 0.3);
  EXPECT_DOUBLE_EQ(back->inferred_jitter_scale, 1.5);
  for (std::size_t j = 0; j < kBodyJoints; ++j) {
    EXPECT_NEAR(back->joints[j].jitter_m, 0.01 + 0.001 * double(j), 1e-9);
    EXPECT_DOUBLE_EQ(back->joints[j].jitter_lag1, 0.6);
    EXPECT_DOUBLE_EQ(back->joints[j].loss_share, 0.1);
    EXPECT_NEAR(back->joints[j].inferred_share, 0.05 * double(j % 3), 1e-12);
    EXPECT_DOUBLE_EQ(back->joints[j].inferred_confidence, 0.4);
  }
  EXPECT_EQ(sensor_model_to_text(*back), sensor_model_to_text(m));
  // the AR coefficient rescales with the rate: 0.6 at 30 Hz is 0.36 at 15 Hz
  EXPECT_NEAR(back->jitter_coefficient(0, 15.0), 0.36, 1e-12);
  EXPECT_NEAR(back->jitter_coefficient(0, 60.0), std::sqrt(0.6), 1e-12);
}

TEST(SensorModel, MalformedFilesRejectedWithLineNumbers) {
  const std::string good = sensor_model_to_text(sample_model());
  ASSERT_TRUE(sensor_model_parse(good, "g.sensor"));
  struct Case {
    std::string text;
    std::string expect;  // substring of the message
  };
  std::vector<Case> cases = {
      {"hello 1\n" + good.substr(good.find('\n') + 1), "g.sensor:1: not a sensor model"},
      {"mosearch-sensor-model 2\n" + good.substr(good.find('\n') + 1), "g.sensor:1: unsupported"},
      {replace_line(good, "hip_width_ratio", "hip_width_ratio nan"),
       "g.sensor:" + std::to_string(line_of(good, "hip_width_ratio")) + ": 'hip_width_ratio': value nan is not finite"},
      {replace_line(good, "fps", "fps -3"), "g.sensor:" + std::to_string(line_of(good, "fps")) + ": fps -3 outside"},
      {replace_line(good, "hand_offset", "hand_offset 0.1 0.2"),
       "g.sensor:" + std::to_string(line_of(good, "hand_offset")) + ": 'hand_offset' takes 1 value, found 2"},
      {replace_line(good, "torso_offset", "torso_offset abc"),
       "g.sensor:" + std::to_string(line_of(good, "torso_offset")) + ": 'torso_offset': 'abc' is not a number"},
      {replace_line(good, "joint head", "joint head 0.01 1.5 0 0.1 0 0.1 0.5"),
       "g.sensor:" + std::to_string(line_of(good, "joint")) + ": lag1 1.5 outside"},
      {replace_line(good, "joint neck", "joint nose 0.01 0.5 0 0.1 0 0.1 0.5"), "unknown joint 'nose'"},
      {replace_line(good, "joint neck", "joint head 0.01 0.5 0 0.1 0 0.1 0.5"), "joint 'head' given twice"},
      {replace_line(good, "body_loss", "colour red"), "unknown key 'colour'"},
      {replace_line(good, "body_loss", "# body_loss removed"), "missing key 'body_loss'"},
      {replace_line(good, "joint torso", ""), "missing 'joint torso' line"},
      {"", "g.sensor:1: empty file"},
  };
  for (const auto& c : cases) {
    auto r = sensor_model_parse(c.text, "g.sensor");
    ASSERT_FALSE(r) << c.expect;
    EXPECT_NE(r.error().message.find(c.expect), std::string::npos) << r.error().message << "\n  expected: " << c.expect;
  }
  // found by the sensor_model fuzz target: a joint name or key with NUL and control bytes was
  // echoed raw into the message; it is quoted as \xNN and cut short
  const std::string binary_name = "righ" + std::string(40, '\0') + "t_shoulder";
  for (const std::string& bad : {replace_line(good, "joint neck", "joint " + binary_name + " 0.01 0.5 0 0.1 0 0.1 0.5"),
                                 replace_line(good, "body_loss", "k\x01\x7f" + std::string(200, 'x') + " 1")}) {
    auto r = sensor_model_parse(bad, "g.sensor");
    ASSERT_FALSE(r);
    const auto& m = r.error().message;
    EXPECT_EQ(m.rfind("g.sensor:", 0), 0u) << m;
    EXPECT_TRUE(std::none_of(m.begin(), m.end(), [](char ch) { return (unsigned char)ch < 0x20 || ch == 0x7f; })) << m;
    EXPECT_LT(m.size(), 200u) << m;
  }
  auto missing = sensor_model_load(test::temp_dir() / "none.sensor");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, core::ErrorCode::not_found);
}

TEST(KinectSim, DefaultOutputUnchangedWithoutModel) {
  auto clip = load_clip("p1_kick.bvh");
  auto mapping = body_map_auto(clip.skeleton).value();
  for (std::uint64_t seed : {1u, 7u}) {
    KinectSimOptions o;
    o.seed = seed;
    o.yaw_deg = seed == 7 ? 40.0 : 0.0;
    auto a = kinect_simulate(clip, mapping, o);
    auto b = kinect_simulate_reference(clip, mapping, o);
    ASSERT_EQ(a.frames.size(), b.frames.size());
    ASSERT_GT(a.frames.size(), 10u);
    EXPECT_EQ(a.meta, b.meta);
    for (std::size_t f = 0; f < a.frames.size(); ++f) {
      EXPECT_EQ(a.frames[f].time_s, b.frames[f].time_s);
      EXPECT_EQ(0, std::memcmp(&a.frames[f].positions, &b.frames[f].positions, sizeof(a.frames[f].positions))) << f;
      EXPECT_EQ(a.frames[f].confidence, b.frames[f].confidence) << f;
    }
  }
}

TEST(KinectSim, ModelPlacementWithoutNoiseMatchesSensorPlace) {
  auto clip = load_clip("p2_wave.bvh");
  auto mapping = body_map_auto(clip.skeleton).value();
  SensorModel m;  // no jitter, no losses: only placement
  m.placement = {1.2, 0.8, 0.3, -0.1, 0.2, 0.05, -0.04};
  KinectSimOptions o;
  o.model = &m;
  auto s = kinect_simulate(clip, mapping, o);
  ASSERT_FALSE(s.frames.empty());
  EXPECT_EQ(s.meta_value("sensor_model"), "sensor");
  int checked = 0;
  for (const auto& f : s.frames) {
    if (f.conf(BodyJoint::left_shoulder) == 0.0f || f.conf(BodyJoint::right_shoulder) == 0.0f) continue;
    if (f.conf(BodyJoint::left_elbow) == 0.0f || f.conf(BodyJoint::left_hand) == 0.0f) continue;
    double t = f.time_s;
    std::vector<glm::vec3> gp(clip.skeleton.size());
    std::vector<glm::quat> gr(clip.skeleton.size());
    forward_kinematics(gp, gr, clip.skeleton, clip_sample(clip, t));
    auto mocap = body_positions(mapping, gp, gr);
    // independent: widths and segment lengths are rigid invariants of the sensor transform
    double w_m = glm::length(mocap[2] - mocap[3]), w_s = glm::length(f[BodyJoint::left_shoulder] - f[BodyJoint::right_shoulder]);
    EXPECT_NEAR(w_s, 1.2 * w_m, 1e-4);
    double fa_m = glm::length(mocap[6] - mocap[4]), fa_s = glm::length(f[BodyJoint::left_hand] - f[BodyJoint::left_elbow]);
    EXPECT_NEAR(fa_s, 1.3 * fa_m, 1e-4);
    double h_m = glm::length(mocap[9] - mocap[10]), h_s = glm::length(f[BodyJoint::left_hip] - f[BodyJoint::right_hip]);
    EXPECT_NEAR(h_s, 0.8 * h_m, 1e-4);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(SensorFit, RecoversKnownParametersFromSimulatedStreams) {
  SensorModel truth;
  truth.name = "truth";
  truth.placement = {1.15, 1.10, 0.20, 0.05, 0.10, 0.02, 0.03};
  for (auto& q : truth.joints) q = {0.03, 0.6, 0.10, 0.2, 0.0, 0.1, 0.5};
  truth.body_loss_share = 0.02;
  truth.body_loss_mean_s = 0.3;
  std::vector<BodyStream> sim, ref;
  std::uint64_t seed = 1;
  // actions that keep every joint in the sensor's view (a raised or punching hand leaves it and
  // is lost for that reason too)
  for (const char* c : {"p1_walk.bvh", "p2_walk.bvh", "p3_walk.bvh", "p4_walk.bvh", "p3_bow.bvh", "p4_bow.bvh",
                        "p1_crouch.bvh", "p2_kick.bvh"}) {
    auto clip = load_clip(c);
    auto mapping = body_map_auto(clip.skeleton).value();
    ref.push_back(clip_to_body_stream(clip, mapping));
    for (int rep = 0; rep < 3; ++rep) {
      KinectSimOptions o;
      o.seed = seed++;
      o.model = &truth;
      sim.push_back(kinect_simulate(clip, mapping, o));
    }
  }
  SensorFitOptions fo;
  fo.name = "recovered";
  auto fit = sensor_model_fit(sim, ref, fo);
  ASSERT_TRUE(fit) << fit.error().message;
  const auto& p = fit->placement;
  EXPECT_NEAR(fit->fps, 30.0, 1e-9);
  EXPECT_NEAR(p.shoulder_width_ratio, 1.15, 0.04);
  EXPECT_NEAR(p.hip_width_ratio, 1.10, 0.05);
  EXPECT_NEAR(p.hand_offset, 0.20, 0.05);
  EXPECT_NEAR(p.foot_offset, 0.05, 0.05);
  EXPECT_NEAR(p.head_offset, 0.10, 0.08);
  EXPECT_NEAR(p.torso_offset, 0.03, 0.03);
  EXPECT_NEAR(p.neck_offset, 0.02, 0.03);
  EXPECT_NEAR(fit->body_loss_share, 0.02, 0.01);
  // head and trunk: slow enough that the still-window jitter estimate sees noise, not motion, and
  // never out of view (a moving hand or foot leaks motion into its estimate: see the report)
  using J = BodyJoint;
  for (J jj : {J::head, J::neck, J::torso, J::left_shoulder, J::right_shoulder, J::left_hip, J::right_hip}) {
    auto j = std::size_t(jj);
    SCOPED_TRACE(std::string(body_joint_name(j)));
    const auto& q = fit->joints[j];
    EXPECT_NEAR(q.jitter_m, 0.03, 0.006);
    EXPECT_NEAR(q.jitter_lag1, 0.6, 0.1);
    if (jj == J::head) continue;  // leaves the view in some frames (lost for that reason too)
    EXPECT_NEAR(q.loss_share, 0.10, 0.03);
    EXPECT_NEAR(q.loss_mean_s, 0.2, 0.06);
  }
}

TEST(SensorAssets, ShippedModelsLoadAndDifferLikeTheirDatasets) {
  const auto dir = test::source_dir() / "assets/sensors";
  std::map<std::string, SensorModel> m;
  for (const char* name : {"utkinect", "msr3d", "msrc12"}) {
    auto r = sensor_model_load(dir / (std::string(name) + ".sensor"));
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->name, name);
    m[name] = *r;
  }
  using J = BodyJoint;
  auto jm = [&](const char* n, J j) { return m[n].joints[std::size_t(j)]; };
  EXPECT_EQ(m["msr3d"].fps, 15.0);
  EXPECT_EQ(m["msrc12"].fps, 30.0);
  EXPECT_LT(m["utkinect"].fps, 15.0);  // only tracked frames stored: steps of mostly 4 sensor frames
  // MSR: neck and torso (spine) almost never confident, with positions kept; Kinect SDK sets have
  // no graded confidence at all
  for (J j : {J::neck, J::torso}) {
    EXPECT_GT(jm("msr3d", j).inferred_share, 0.9);
    EXPECT_LT(jm("msr3d", j).inferred_confidence, 0.1);
    EXPECT_EQ(jm("utkinect", j).inferred_share, 0.0);
    EXPECT_EQ(jm("msrc12", j).inferred_share, 0.0);
  }
  EXPECT_GT(m["msr3d"].inferred_jitter_scale, 1.0);
  // MSRC-12 has ~7.5% empty rows, UTKinect drops untracked frames: both lose whole bodies
  EXPECT_GT(m["msrc12"].body_loss_share, 0.05);
  EXPECT_GT(m["utkinect"].body_loss_share, 0.05);
  // MSR's own tracker puts the hips much wider apart than the Kinect SDK does
  EXPECT_GT(m["msr3d"].placement.hip_width_ratio, 1.5 * m["msrc12"].placement.hip_width_ratio);
  // Kinect SDK hands are hand centres, mocap's are wrists: further along the forearm
  for (const char* n : {"utkinect", "msr3d", "msrc12"}) {
    EXPECT_GT(m[n].placement.hand_offset, 0.2) << n;
    // hands jitter more than the torso
    EXPECT_GT(jm(n, J::right_hand).jitter_m, 1.5 * jm(n, J::torso).jitter_m) << n;
  }
  // the depth-camera skeletons of MSR are noisier than the Kinect SDK's
  EXPECT_GT(jm("msr3d", J::torso).jitter_m, 2.0 * jm("msrc12", J::torso).jitter_m);
}
