// The command-line tools under careless and hostile input, run as a user would (an argument
// vector, no shell): every bad option value is refused under the option's own name, an output
// that is an input is refused and the input survives, special files are refused rather than
// hung on, JSON stays valid with names that are not UTF-8, and nothing ends in a signal or
// "terminate called".

#include <engine/assets/body_stream_io.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/process.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>

#include <string>
#include <vector>

using namespace engine;

namespace {

std::string clips_dir() { return (test::source_dir() / "assets" / "motion" / "clips").string(); }
std::string a_clip() { return (test::source_dir() / "assets" / "motion" / "clips" / "p1_walk.bvh").string(); }
std::string a_stream() { return (test::source_dir() / "assets" / "motion" / "streams" / "p5_kick.csv").string(); }
std::string character() { return (test::source_dir() / "assets" / "characters" / "humanoid.glb").string(); }

// A refusal: a normal exit with the failure status `rc` (never a signal), errors that start with
// `starts` (a tool's "mosearch: error: " line; a usage error's goes on with the option's name)
// and say `needle`, and no sign of an escaped exception.
void expect_refused(const test::ToolRun& r, const std::string& needle, const std::string& what, int rc = 1,
                    const std::string& starts = "mosearch: error: ") {
  EXPECT_EQ(r.signal, 0) << what << " ended by a signal:\n" << r.err;
  EXPECT_EQ(r.rc, rc) << what << (r.rc == 0 ? " was accepted:\n" : ": another exit status:\n") << r.out << r.err;
  EXPECT_EQ(r.err.rfind(starts, 0), 0u) << what << ": the errors do not start with '" << starts << "':\n" << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << what << ": the errors do not say '" << needle << "':\n" << r.err;
  EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << what;
  EXPECT_LT(r.err.size(), 2000u) << what << ": one short message, not a dump";
}

struct BadOption {
  std::filesystem::path tool;
  std::vector<std::string> before;  ///< the subcommand and the required arguments
  std::string option;
  std::vector<std::string> values;  ///< besides the values every numeric option refuses
};

void check_bad_options(const std::vector<BadOption>& cases) {
  const std::vector<std::string> always = {"nan", "inf", "-inf", "1e999", "abc", "12abc"};
  for (const auto& c : cases) {
    auto values = always;
    values.insert(values.end(), c.values.begin(), c.values.end());
    for (const auto& v : values) {
      auto args = c.before;
      args.push_back(c.option);
      args.push_back(v);
      // a usage error: exit status 2, its first line "TOOL: error: OPTION: why", as the tool's other errors
      const std::string tool = c.tool.filename().string();
      expect_refused(test::run_tool(c.tool, args), c.option, tool + " " + c.option + " " + v, engine::core::kUsageError,
                     tool + ": error: " + c.option + ": ");
    }
  }
}

}  // namespace

TEST(HostileOptions, MosearchRefusesEveryBadNumberUnderTheOptionsOwnName) {
  const auto out = (test::temp_dir() / "never").string();
  const std::vector<std::string> index{"index", clips_dir(), "--out", out};
  const std::vector<std::string> query{"query", "--index", out, a_stream()};
  const std::vector<std::string> sim{"simulate", a_clip(), "--out", out};
  const std::vector<std::string> conv{"convert", a_clip(), "--out", out};
  const std::vector<std::string> eval{"eval", clips_dir()};
  const std::vector<std::string> exp{"export", "--index", out, "--clip", "x", "--character", character(), "--out", out + ".glb"};
  check_bad_options({
      {ENGINE_MOSEARCH, index, "--window-s", {"0", "-2", "1e9"}},
      {ENGINE_MOSEARCH, index, "--alpha", {"0", "-1", "1.5", "99999999999999999999"}},
      {ENGINE_MOSEARCH, index, "--trees", {"0", "-3", "100000000"}},
      {ENGINE_MOSEARCH, index, "--candidates", {"-1"}},
      {ENGINE_MOSEARCH, index, "--seed", {"-1"}},
      {ENGINE_MOSEARCH, index, "--threads", {"-1", "100000"}},
      {ENGINE_MOSEARCH, index, "--sensor-copies", {"-2", "1000"}},
      {ENGINE_MOSEARCH, query, "--start-s", {"-5"}},
      {ENGINE_MOSEARCH, query, "--top", {"0", "-1"}},
      {ENGINE_MOSEARCH, sim, "--distance", {"0", "-1", "1e6"}},
      {ENGINE_MOSEARCH, sim, "--yaw", {"1e6"}},
      {ENGINE_MOSEARCH, sim, "--noise", {"-0.1", "100"}},
      {ENGINE_MOSEARCH, sim, "--dropout-rate", {"-1", "1e9"}},
      {ENGINE_MOSEARCH, sim, "--seed", {"-1"}},
      {ENGINE_MOSEARCH, conv, "--units", {"0", "-1"}},
      {ENGINE_MOSEARCH, conv, "--fps", {"0", "-30", "1e12"}},
      {ENGINE_MOSEARCH, conv, "--skip-frames", {"-2"}},
      {ENGINE_MOSEARCH, eval, "--seeds", {"0", "1000"}},
      {ENGINE_MOSEARCH, eval, "--queries-per-clip", {"0", "-1"}},
      {ENGINE_MOSEARCH, exp, "--offset-s", {"-1"}},
      {ENGINE_MOSEARCH, exp, "--length-s", {"-1"}},
  });
  EXPECT_FALSE(std::filesystem::exists(out));
}

#ifdef ENGINE_VIEWER
TEST(HostileOptions, SamplesRefuseEveryBadNumberUnderTheOptionsOwnName) {
  const std::vector<std::string> viewer{character(), "--headless", "--out", (test::temp_dir() / "v").string()};
  const std::vector<std::string> demo{"--headless", "--out", (test::temp_dir() / "k").string()};
  check_bad_options({
      {ENGINE_VIEWER, viewer, "--frames", {"0", "-1", "1e12"}},
      {ENGINE_VIEWER, viewer, "--width", {"0", "-640", "100000"}},
      {ENGINE_VIEWER, viewer, "--height", {"0", "-480", "100000"}},
      {ENGINE_VIEWER, viewer, "--fps", {"0", "-30"}},
      {ENGINE_KINECT_RETRIEVAL, demo, "--width", {"0", "-640", "100000"}},
      {ENGINE_KINECT_RETRIEVAL, demo, "--height", {"0", "100000"}},
      {ENGINE_KINECT_RETRIEVAL, demo, "--frames", {"-1"}},
      {ENGINE_KINECT_RETRIEVAL, demo, "--png-every", {"0", "-1"}},
  });
  auto r = test::run_tool(ENGINE_ENGINE_TOUR, {"-5"});
  expect_refused(r, "FRAMES: a whole number", "engine_tour -5", 2, "usage: engine_tour");
  r = test::run_tool(ENGINE_ENGINE_TOUR, {"lots"});
  expect_refused(r, "FRAMES: a whole number", "engine_tour lots", 2, "usage: engine_tour");
}
#endif

// A command line the tool cannot parse (an option it does not know, a missing required one, a
// stray argument) reads as its other errors do: "TOOL: error: ...", exit status 2. CLI11's own
// exit() printed the message bare and exited 105-109.
TEST(HostileOptions, UsageErrorsAreTheToolsOwnErrorLine) {
  struct Case {
    std::filesystem::path tool;
    std::vector<std::string> args;
    std::string says;
  };
  std::vector<Case> cases = {
      {ENGINE_MOSEARCH, {"query", a_stream()}, "--index is required"},
      {ENGINE_MOSEARCH, {"inspect", a_clip(), "--no-such-option"}, "--no-such-option"},
      {ENGINE_MOSEARCH, {"no-such-command"}, "unknown command 'no-such-command' (commands: inspect, convert"},
      {ENGINE_MOSEARCH, {"--no-such-option"}, "unknown command '--no-such-option' (commands: inspect"},
      {ENGINE_BODYTRACK, {"no-such-command"}, "unknown command 'no-such-command' (commands: train, eval"},
      {ENGINE_BODYTRACK, {"eval", "--no-such-option"}, "--no-such-option"},
      {ENGINE_BODYTRACK, {"copies", a_clip()}, "--out is required"},
      // option values of their own syntax are usage errors too (they were exit 1, checked after parsing)
      {ENGINE_MOSEARCH, {"index", clips_dir(), "--out", "never.idx", "--part-confidence", "elbow=2"}, "--part-confidence: 'elbow=2'"},
      // a weight that is not a number was taken as NaN and used (atof), and trailing text ignored
      {ENGINE_MOSEARCH, {"index", clips_dir(), "--out", "never.idx", "--part-confidence", "left_arm=nan"}, "--part-confidence: 'left_arm=nan'"},
      {ENGINE_MOSEARCH, {"index", clips_dir(), "--out", "never.idx", "--time-confidence", "0-1=0.5x"}, "--time-confidence: '0-1=0.5x'"},
      {ENGINE_MOSEARCH, {"index", clips_dir(), "--out", "never.idx", "--time-confidence", "nan-1=0"}, "--time-confidence: 'nan-1=0'"},
      {ENGINE_MOSEARCH, {"query", "--index", "x.idx", a_stream(), "--time-confidence", "5"}, "--time-confidence: '5'"},
      {ENGINE_MOSEARCH, {"index", clips_dir(), "--out", "never.idx", "--sensor-models", "/no/such"}, "--sensor-models: '/no/such' is not shipped"},
      {ENGINE_MOSEARCH, {"eval", "--protocol", "real", "--split", "training"}, "--split: training not in {validation,test,all}"},
      {ENGINE_MOSEARCH, {"eval", "--missing-part", "tail"}, "--missing-part: tail not in"},
      {ENGINE_MOSEARCH, {"index", clips_dir(), "--out", "never.idx", "--seed", "18446744073709551616"}, "18446744073709551616 is outside"},
      // an empty path (a script's unset variable) is not "no index": it was taken as the default
      {ENGINE_MOSEARCH, {"convert", a_clip(), "--out", ""}, "--out: an empty path"},
      {ENGINE_MOSEARCH, {"query", "--index", "", a_stream()}, "--index: an empty path"},
      {ENGINE_FIT_SENSOR_MODELS, {"--data", "somewhere"}, "--out is required"},
      {ENGINE_FIT_SENSOR_MODELS, {"--data", "a", "--out", "b", "--no-such-option"}, "--no-such-option"},
  };
#ifdef ENGINE_VIEWER
  cases.push_back({ENGINE_VIEWER, {character(), "--no-such-option"}, "--no-such-option"});
  cases.push_back({ENGINE_KINECT_RETRIEVAL, {"--headless", "stray"}, "stray"});
  cases.push_back({ENGINE_GAMEPLAY_PROTOTYPE, {"--no-such-option"}, "--no-such-option"});
  cases.push_back({ENGINE_KINECT_RETRIEVAL, {"--headless", "--index", ""}, "--index: an empty path"});
  cases.push_back({ENGINE_GAMEPLAY_PROTOTYPE, {"--headless", "--clip-character", ""}, "--clip-character: an empty path"});
#endif
  for (const auto& c : cases) {
    const std::string tool = c.tool.filename().string();
    expect_refused(test::run_tool(c.tool, c.args), c.says, tool + " " + c.args.back(), engine::core::kUsageError, tool + ": error: ");
  }
  // the pointer names the command's own help
  auto r = test::run_tool(ENGINE_MOSEARCH, {"query", a_stream()});
  EXPECT_NE(r.err.find("Run 'mosearch query --help'"), std::string::npos) << r.err;
  // --help is not an error
  auto help = test::run_tool(ENGINE_MOSEARCH, {"query", "--help"});
  EXPECT_EQ(help.rc, 0) << help.err;
  EXPECT_NE(help.out.find("--index"), std::string::npos) << help.out;
}

TEST(HostileOutputs, AnOutputThatIsAnInputIsRefusedAndTheInputSurvives) {
  const auto dir = test::temp_dir();
  const auto bvh = dir / "walk.bvh", csv = dir / "walk.csv", glb = dir / "hero.glb";
  std::filesystem::copy_file(a_clip(), bvh);
  std::filesystem::copy_file(a_stream(), csv);
  std::filesystem::copy_file(character(), glb);
  std::filesystem::create_symlink(bvh, dir / "link.bvh");
  const auto before_bvh = *core::read_file(bvh), before_glb = *core::read_file(glb);
  expect_refused(test::run_tool(ENGINE_MOSEARCH, {"convert", bvh.string(), "--out", bvh.string()}), "same file as the input",
                 "convert onto itself");
  expect_refused(test::run_tool(ENGINE_MOSEARCH, {"simulate", bvh.string(), "--out", (dir / "link.bvh").string()}),
                 "same file as the input", "simulate onto a link to its input");
  expect_refused(test::run_tool(ENGINE_MOSEARCH, {"index", dir.string(), "--out", bvh.string(), "--trees", "2"}),
                 "same file as the input", "index over one of its clips");
  expect_refused(test::run_tool(ENGINE_MOSEARCH, {"features", "--index", csv.string(), "--out", csv.string()}),
                 "same file as the input", "features over the index");
  expect_refused(test::run_tool(ENGINE_MOSEARCH, {"export", "--index", csv.string(), "--clip", "x", "--character", glb.string(),
                                                  "--out", glb.string()}),
                 "same file as the input", "export over the character");
  EXPECT_EQ(*core::read_file(bvh), before_bvh);
  EXPECT_EQ(*core::read_file(glb), before_glb);
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "link.bvh"));
}

TEST(HostileOptions, BodytrackRefusesBadNumbersAndPathsBeforeAnyWork) {
  // every check comes before the renderer starts or a shot is drawn (a training run takes
  // minutes): these exit at once, with no GPU
  const auto dir = test::temp_dir();
  const auto forest = (dir / "model.forest").string();
  const auto never = (dir / "never.forest").string();
  check_bad_options({
      {ENGINE_BODYTRACK, {"eval"}, "--bandwidth", {"0", "-1"}},
      {ENGINE_BODYTRACK, {"retrieval"}, "--min-cutoff", {"0", "-1"}},
      {ENGINE_BODYTRACK, {"retrieval"}, "--beta", {"-1"}},
      {ENGINE_BODYTRACK, {"retrieval"}, "--query-distance", {"0", "-1", "5", "nan"}},
      {ENGINE_BODYTRACK, {"retrieval"}, "--tracked-copies", {"-1", "4"}},
      {ENGINE_BODYTRACK, {"train", "--out", never}, "--seed", {"-1", "99999999999999999999"}},
      {ENGINE_BODYTRACK, {"train", "--out", never}, "--images", {"0", "-1"}},
      {ENGINE_BODYTRACK, {"train", "--out", never}, "--pixels", {"0", "-1", "5001"}},
      {ENGINE_BODYTRACK, {"train", "--out", never}, "--candidates", {"0", "-1", "20001"}},
      {ENGINE_BODYTRACK, {"train", "--out", never}, "--thresholds", {"0", "-1", "1001"}},
      {ENGINE_BODYTRACK, {"train", "--out", never}, "--split-samples", {"1", "-1", "10000001"}},
      {ENGINE_BODYTRACK, {"train", "--out", never}, "--leave-out-performer", {"0", "4", "-1"}},
      {ENGINE_BODYTRACK, {"retrieval", "--validation"}, "--validation-performer", {"0", "4"}},
      {ENGINE_BODYTRACK, {"copies", clips_dir(), "--out", (dir / "copies").string()}, "--bodies", {"0", "4"}},
  });
  ASSERT_TRUE(core::write_file_atomic(forest, std::string("not a forest")));
  const std::string starts = "bodytrack: error: ";
  auto refused = [&](const std::vector<std::string>& args, const std::string& needle) {
    std::string what;
    for (const auto& a : args) what += a + " ";
    expect_refused(test::run_tool(ENGINE_BODYTRACK, args), needle, what, 1, starts);
  };
  refused({"train", "--out", dir.string()}, "--out: " + dir.string() + " is a folder");
  refused({"train", "--out", (dir / "no" / "x.forest").string()}, "no such folder");
  refused({"train", "--out", forest, "--trees-from", forest}, "same file as the input");
  refused({"train", "--out", never, "--trees-from", (dir / "missing.forest").string()}, "missing.forest");
  // the trees are kept as they are: options that shape them are refused, not silently ignored
  refused({"train", "--out", never, "--trees-from", forest, "--candidates", "500"}, "--candidates: not used with --trees-from");
  refused({"train", "--out", never, "--trees-from", forest, "--depth", "12"}, "--depth: not used with --trees-from");
  refused({"train", "--out", never, "--trees-from", forest, "--leave-out-performer", "3"}, "--leave-out-performer: not used with --trees-from");
  refused({"retrieval", "--validation-performer", "2"}, "--validation-performer: only with --validation");
  refused({"eval", "--model", forest, "--json", forest}, "same file as the input");
  refused({"eval", "--json", dir.string()}, "is a folder");
  refused({"retrieval", "--answers", dir.string()}, "is a folder");
  refused({"retrieval", "--model", forest, "--answers", forest}, "same file as the input");
  refused({"eval", "--data", forest}, "--data: " + forest + " is not a folder");
  refused({"eval", "--model", ""}, "--model: an empty value");
  refused({"shots", "--out", ""}, "--out: an empty value");
  refused({"shots", "--out", forest}, "exists and is not a folder");
  refused({"shots", "--out", (dir / "s").string(), "--model", forest}, "--model: only used with --track");
  // pose folders: named in the error when they list no clips, refused where nothing would use them
  refused({"train", "--out", never, "--poses", dir.string()}, dir.string());
  refused({"eval", "--poses", dir.string()}, "--poses, --unseen-poses: only with --validation");
  refused({"eval", "--validation", "--unseen-poses", dir.string()}, dir.string());
  const auto poses = dir / "poses";
  std::filesystem::create_directories(poses);
  ASSERT_TRUE(core::write_file_atomic(poses / "labels.csv", std::string("file,class\nnot_there.bvh,walk\n")));
  refused({"train", "--out", never, "--poses", poses.string() + "/"}, "not_there.bvh, which is not a file");
  // the copies' folder is read whole by `mosearch index --sensed`: not an input, not a folder
  // with a labels.csv; the clips and the model are read before the renderer starts
  refused({"copies", clips_dir(), "--out", clips_dir()}, "holds the inputs");
  refused({"copies", a_clip(), "--out", clips_dir()}, "holds the inputs");
  // written whole: a folder holding copies of another run is refused, not mixed in
  std::filesystem::create_directories(dir / "old_copies");
  ASSERT_TRUE(core::write_file_atomic(dir / "old_copies" / "clips_p1_walk.x0.65.csv", std::string("time\n")));
  refused({"copies", clips_dir(), "--out", (dir / "old_copies").string()}, "already holds 1 .csv files");
  refused({"copies", clips_dir(), "--out", poses.string()}, "holds a labels.csv");
  refused({"copies", (dir / "no_clips").string(), "--out", (dir / "copies").string()}, "no_clips: no such file or folder");
  refused({"copies", clips_dir(), "--out", (dir / "copies").string(), "--model", forest}, forest);
  EXPECT_FALSE(std::filesystem::exists(dir / "copies"));
  EXPECT_EQ(*core::read_file(forest), "not a forest");
  EXPECT_FALSE(std::filesystem::exists(never));
}

TEST(HostileInputs, OniProbeSaysWhatItIsAndWhatIsMissing) {
  // the probe the engine runs before OpenNI2 opens a recording, run by hand: --help is help, a
  // path that is not there or not a file is said so (not OpenNI's "couldn't open device")
  auto help = test::run_tool(ENGINE_ONI_PROBE, {"--help"});
  EXPECT_EQ(help.rc, 0) << help.err;
  EXPECT_EQ(help.out.rfind("usage: engine_oni_probe FILE.oni", 0), 0u) << help.out;
  const auto dir = test::temp_dir();
  expect_refused(test::run_tool(ENGINE_ONI_PROBE, {(dir / "missing.oni").string()}), "missing.oni: no such file", "a missing file", 2,
                 "engine_oni_probe: ");
  expect_refused(test::run_tool(ENGINE_ONI_PROBE, {dir.string()}), "not a file", "a folder", 2, "engine_oni_probe: ");
  expect_refused(test::run_tool(ENGINE_ONI_PROBE, {}), "usage: engine_oni_probe FILE.oni", "no argument", 2, "usage: ");
}

TEST(HostileInputs, MakeCharacterRefusesSkeletonsWithNoMeshToBuild) {
  // the audit's cases (2026-12-18): a skeleton whose bones all have length 0 gave a glTF with
  // empty accessors (which glTF forbids), and one with offsets of 1e20 a mesh of NaN, both exit 0
  const auto dir = test::temp_dir();
  auto bvh = [&](const std::string& name, const std::string& offset) {
    const auto path = dir / name;
    EXPECT_TRUE(core::write_file_atomic(path, "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
                                              " JOINT Spine\n {\n  OFFSET " + offset + "\n  CHANNELS 3 Zrotation Yrotation Xrotation\n"
                                              "  End Site\n  {\n   OFFSET " + offset + "\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n"
                                              "0 0 0 0 0 0\n"));
    return path.string();
  };
  const auto out = (dir / "out.glb").string();
  expect_refused(test::run_tool(ENGINE_MAKE_CHARACTER, {bvh("flat.bvh", "0 0 0"), out}), "every joint's OFFSET is zero", "zero offsets", 1,
                 "make_character: error: ");
  expect_refused(test::run_tool(ENGINE_MAKE_CHARACTER, {bvh("far.bvh", "0 1e20 0"), out}), "offsets out of any body's range",
                 "offsets of 1e20", 1, "make_character: error: ");
  EXPECT_FALSE(std::filesystem::exists(out));
  // a sane one is made, and --help is not an error
  auto ok = test::run_tool(ENGINE_MAKE_CHARACTER, {bvh("fine.bvh", "0 40 0"), out});
  EXPECT_EQ(ok.rc, 0) << ok.err;
  EXPECT_TRUE(std::filesystem::exists(out));
  auto help = test::run_tool(ENGINE_MAKE_CHARACTER, {"--help"});
  EXPECT_EQ(help.rc, 0) << help.err;
  EXPECT_NE(help.out.find("usage: make_character"), std::string::npos) << help.out;
}

TEST(HostileInputs, FitSensorModelsRefusesRecordingsItCannotReadInsteadOfLeavingThemOut) {
  // the audit's cases (2026-12-18): a recording replaced by a folder, a FIFO or a link to
  // /dev/zero was left out of the fit with no word, and --data naming a file said "no such folder"
  const auto dir = test::temp_dir();
  const auto data = dir / "data";
  std::filesystem::create_directories(data / "cmu_bvh_mb");
  std::filesystem::copy_file(a_clip(), data / "cmu_bvh_mb" / "01_01.bvh");
  const auto joints = data / "utkinect_action3d" / "joints";
  std::filesystem::create_directories(joints);
  const auto out = (dir / "out").string();
  auto refused = [&](const std::string& needle, const std::string& what, const std::vector<std::string>& args) {
    expect_refused(test::run_tool(ENGINE_FIT_SENSOR_MODELS, args), needle, what, 1, "fit_sensor_models: error: ");
  };
  std::filesystem::create_directory(joints / "joints_s01_e01.txt");
  refused("joints_s01_e01.txt: not a regular file", "a folder named like a recording", {"--data", data.string(), "--out", out});
  std::filesystem::remove(joints / "joints_s01_e01.txt");
  ASSERT_EQ(::mkfifo((joints / "joints_s01_e02.txt").c_str(), 0600), 0);
  refused("joints_s01_e02.txt: not a regular file", "a FIFO", {"--data", data.string(), "--out", out});
  std::filesystem::remove(joints / "joints_s01_e02.txt");
  std::filesystem::create_symlink("/dev/zero", joints / "joints_s01_e03.txt");
  refused("joints_s01_e03.txt: not a regular file", "a link to /dev/zero", {"--data", data.string(), "--out", out});
  refused(a_clip() + ": not a folder", "--data naming a file", {"--data", a_clip(), "--out", out});
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(out) / "utkinect.sensor"));
}

#ifdef ENGINE_VIEWER
TEST(HostileOutputs, AnInputKeptInTheOutputFolderUnderANameTheRunWritesIsRefused) {
  // the second audit's cases (2026-12-18): a recording or stream named results.json, a
  // character named viewer.mp4 or frame_0003.png in the --out folder was replaced by the run's
  // own output, exit 0. Checked before any frame is drawn, so no GPU is needed here.
  const auto dir = test::temp_dir();
  const auto results = dir / "results.json", video = dir / "viewer.mp4", frame = dir / "frame_0003.png";
  std::filesystem::copy_file(a_stream(), results);
  std::filesystem::copy_file(character(), video);
  std::filesystem::copy_file(character(), frame);
  expect_refused(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--frames", "3", "--out", dir.string(), "--stream", results.string()}),
                 "holds the input " + results.string() + " under a name this run writes there (results.json)", "a stream named results.json",
                 1, "kinect_retrieval: error: ");
  expect_refused(test::run_tool(ENGINE_VIEWER, {video.string(), "--headless", "--frames", "3", "--out", dir.string()}),
                 "under a name this run writes there (viewer.mp4)", "a character named viewer.mp4", 1, "viewer: error: ");
  expect_refused(test::run_tool(ENGINE_VIEWER, {frame.string(), "--headless", "--frames", "3", "--out", dir.string()}),
                 "under a name this run writes there (frame_*.png)", "a character named like a frame", 1, "viewer: error: ");
  // a depth model named but not one is an error, not a warning and a run without bodies
  const auto garbage = dir / "garbage.forest";
  ASSERT_TRUE(core::write_file_atomic(garbage, std::string("not a forest")));
  const auto out2 = (dir / "out2").string();
  expect_refused(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--frames", "3", "--out", out2, "--depth-replay", a_clip(),
                                                          "--depth-model", garbage.string()}),
                 "--depth-model: " + garbage.string() + ": not a body-part forest file", "a garbage depth model", 1, "kinect_retrieval: error: ");
  expect_refused(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--frames", "3", "--out", out2, "--depth-model", garbage.string()}),
                 "use it with --openni, --freenect or --depth-replay", "a depth model without a sensor", 1, "kinect_retrieval: error: ");
  EXPECT_EQ(*core::read_file(results), *core::read_file(a_stream()));
  EXPECT_EQ(*core::read_file(video), *core::read_file(character()));
  EXPECT_EQ(*core::read_file(frame), *core::read_file(character()));
}
#endif

TEST(HostileInputs, FoldersFifosAndDevicesAreRefusedNotHungOn) {
  const auto dir = test::temp_dir();
  std::filesystem::create_directory(dir / "folder.bvh");
  ASSERT_EQ(::mkfifo((dir / "pipe.bvh").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir / "pipe.csv").c_str(), 0600), 0);
  std::filesystem::create_symlink("/dev/zero", dir / "zero.bvh");
  std::filesystem::create_symlink("/dev/zero", dir / "zero.idx");
  const auto out = (dir / "out.csv").string();
  for (const char* name : {"folder.bvh", "pipe.bvh", "zero.bvh"}) {
    const auto p = (dir / name).string();
    expect_refused(test::run_tool(ENGINE_MOSEARCH, {"inspect", p}), name, std::string("inspect ") + name);
    expect_refused(test::run_tool(ENGINE_MOSEARCH, {"convert", p, "--out", out}), name, std::string("convert ") + name);
  }
  expect_refused(test::run_tool(ENGINE_MOSEARCH, {"query", "--index", (dir / "zero.idx").string(), a_stream()}), "zero.idx",
                 "an index that is /dev/zero");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(HostileInputs, JsonStaysValidWhenNamesAreNotUtf8) {
  // a BVH written by a tool in Latin-1: "Tête" and a stray byte in a joint name
  auto text = *core::read_file(a_clip());
  auto at = text.find("JOINT ");
  ASSERT_NE(at, std::string::npos);
  auto end = text.find('\n', at);
  text.replace(at, end - at, "JOINT T\xeate\xff");
  const auto dir = test::temp_dir();
  ASSERT_TRUE(core::write_file_atomic(dir / "latin1.bvh", text));
  auto r = test::run_tool(ENGINE_MOSEARCH, {"inspect", (dir / "latin1.bvh").string(), "--json"});
  ASSERT_EQ(r.signal, 0) << r.err;
  if (r.rc != 0) {
    EXPECT_EQ(r.err.find('\xff'), std::string::npos) << "raw bytes echoed: " << r.err;  // refused: said cleanly
    return;
  }
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << "not valid JSON (UTF-8): " << r.out.substr(0, 200);
  ASSERT_FALSE(j["clips"].empty());
  EXPECT_GT(j["clips"][0]["joints"].size(), 10u);
}

TEST(HostileInputs, StreamsWrittenByConvertAreAlwaysReadableByQuery) {
  // a BVH at an absurd frame rate: convert refuses it or writes a stream whose times still increase
  auto text = *core::read_file(a_clip());
  auto at = text.find("Frame Time:");
  ASSERT_NE(at, std::string::npos);
  const auto dir = test::temp_dir();
  for (const char* ft : {"0.0000001", "1e-12", "0.00001"}) {
    auto t = text;
    t.replace(at, t.find('\n', at) - at, std::string("Frame Time: ") + ft);
    ASSERT_TRUE(core::write_file_atomic(dir / "fast.bvh", t));
    const auto out = dir / "fast.csv";
    std::filesystem::remove(out);
    auto r = test::run_tool(ENGINE_MOSEARCH, {"convert", (dir / "fast.bvh").string(), "--out", out.string()});
    ASSERT_EQ(r.signal, 0) << r.err;
    if (r.rc != 0) {
      EXPECT_NE(r.err.find("fast.bvh"), std::string::npos) << r.err;
      continue;
    }
    auto s = assets::body_stream_load(out);
    ASSERT_TRUE(s) << "frame time " << ft << ": convert wrote a stream query cannot read: " << s.error().message;
    for (std::size_t i = 1; i < s->frames.size(); ++i) ASSERT_GT(s->frames[i].time_s, s->frames[i - 1].time_s) << ft;
  }
}

namespace {
// Runs a tool as if the disk filled up after `bytes`: a file size limit, inherited by the child,
// with SIGXFSZ ignored so that a write past it fails (EFBIG) as on a full disk (ENOSPC).
test::ToolRun run_on_a_full_disk(const std::vector<std::string>& args, rlim_t bytes) {
  struct rlimit old {};
  ::getrlimit(RLIMIT_FSIZE, &old);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit lim = old;
  lim.rlim_cur = bytes;
  ::setrlimit(RLIMIT_FSIZE, &lim);
  auto r = test::run_tool(ENGINE_MOSEARCH, args);
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  return r;
}
}  // namespace

TEST(HostileOutputs, AFullDiskLeavesTheOldFileAndExitsNonZero) {
  const auto dir = test::temp_dir();
  const auto idx = dir / "lib.idx", glb = dir / "kick.glb";
  auto r = test::run_tool(ENGINE_MOSEARCH, {"index", clips_dir(), "--out", idx.string(), "--trees", "2"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::vector<std::string> exp{"export", "--index", idx.string(), "--clip", "p1_kick", "--character", character(), "--out",
                                     glb.string()};
  r = test::run_tool(ENGINE_MOSEARCH, exp);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto good_glb = *core::read_file(glb), good_idx = *core::read_file(idx);
  ASSERT_GT(good_glb.size(), 8192u);
  // the same export again, and the index again, with the disk full after 4 KB
  r = run_on_a_full_disk(exp, 4096);
  expect_refused(r, "kick.glb: write failed", "export on a full disk");
  r = run_on_a_full_disk({"index", clips_dir(), "--out", idx.string(), "--trees", "2"}, 4096);
  expect_refused(r, "lib.idx: write failed", "index on a full disk");
  EXPECT_EQ(*core::read_file(glb), good_glb);
  EXPECT_EQ(*core::read_file(idx), good_idx);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2u) << "a temp file was left behind";
}

TEST(MosearchErrors, EachFailureIsOneErrorLineNamingTheFileAndExitOne) {
  const auto dir = test::temp_dir();
  // a sensed-copies folder holding a body stream that names no clip
  std::filesystem::create_directories(dir / "sensed");
  std::filesystem::copy_file(a_stream(), dir / "sensed" / "p5_kick.csv");
  // and one holding only a copy of a clip not indexed
  std::filesystem::create_directories(dir / "sensed_other");
  ASSERT_TRUE(core::write_file_atomic(dir / "sensed_other" / "z.csv",
                                      "# clip: /elsewhere/other/z.bvh\n# animation: z\n" + core::read_file(a_stream()).value()));
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::string readme = (test::source_dir() / "README.md").string();
  const std::vector<Case> cases = {
      {{"inspect", "/no/such/file.bvh"}, "/no/such/file.bvh: no such file"},
      {{"convert", readme, "--out", (dir / "x.csv").string()}, "README.md: not a motion file"},
      {{"query", "--index", readme, a_stream()}, "README.md"},
      // checked before the evaluation's minutes of work, not after them
      {{"eval", "--protocol", "real", "--data", "/no/such/data", "--answers", dir.string()}, "--answers: " + dir.string() + " is a folder"},
      {{"index", clips_dir(), "--out", (dir / "never.idx").string(), "--sensed", (dir / "sensed").string()},
       "--sensed: " + (dir / "sensed" / "p5_kick.csv").string() + ": a sensed copy names its clip"},
      {{"index", clips_dir(), "--out", (dir / "never.idx").string(), "--sensed", (dir / "sensed_other").string()},
       "none of its 1 copies is of a clip being indexed"},
      {{"index", clips_dir(), "--out", (dir / "never.idx").string(), "--sensed", (dir / "sensed_other").string(), "--sensed",
        (dir / "sensed_other" / ".").string()},
       "is given twice"},
  };
  for (const auto& c : cases) {
    auto r = test::run_tool(ENGINE_MOSEARCH, c.args);
    EXPECT_EQ(r.rc, 1) << c.args[0] << ": " << r.err;
    ASSERT_FALSE(r.err.empty()) << c.args[0];
    EXPECT_EQ(r.err.rfind("mosearch: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << "expected '" << c.says << "' in: " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "never.idx"));
}

// A sample given a file it cannot read: exit status 1 and one "<tool>: error:" line that names
// the file (these were ctest WILL_FAIL tests, which pass on any failure, a crash included).
namespace {
void expect_one_error_line(const test::ToolRun& r, const std::string& tool, const std::string& names) {
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.rc, 1) << r.out << r.err;
  EXPECT_EQ(r.err.rfind(tool + ": error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << "expected '" << names << "' in: " << r.err;
}
}  // namespace

#ifdef ENGINE_VIEWER
TEST(Viewer, BadFileFails) {
  const auto readme = (test::source_dir() / "README.md").string();
  expect_one_error_line(test::run_tool(ENGINE_VIEWER, {readme, "--headless", "--out", (test::temp_dir() / "v").string()}), "viewer",
                        readme);
  const auto missing = (test::temp_dir() / "missing.csv").string();
  expect_one_error_line(test::run_tool(ENGINE_VIEWER, {character(), "--headless", "--stream", missing}), "viewer", missing);
}

TEST(GameplayPrototype, BadStreamFails) {
  const auto readme = (test::source_dir() / "README.md").string();
  const auto out = test::temp_dir() / "g";
  expect_one_error_line(test::run_tool(ENGINE_GAMEPLAY_PROTOTYPE, {"--headless", "--stream", readme, "--out", out.string()}),
                        "gameplay_prototype", readme);
  const auto missing = (test::temp_dir() / "missing.bvh").string();
  expect_one_error_line(test::run_tool(ENGINE_GAMEPLAY_PROTOTYPE, {"--headless", "--simulate", missing, "--out", out.string()}),
                        "gameplay_prototype", missing);
}

TEST(KinectRetrieval, BadIndexFails) {
  const auto readme = (test::source_dir() / "README.md").string();
  expect_one_error_line(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--index", readme, "--out", (test::temp_dir() / "k").string()}),
                        "kinect_retrieval", readme);
}

TEST(KinectRetrieval, SensorWithoutItsTrackerFails) {
  // --freenect and --depth-replay need the depth tracker's model: its absence is one error naming the file
  const auto out = (test::temp_dir() / "k").string();
  const auto missing = (test::temp_dir() / "missing.forest").string();
  expect_one_error_line(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--freenect", "--depth-model", missing, "--out", out}),
                        "kinect_retrieval", missing);
  expect_one_error_line(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--freenect", "0", "--tracker", "nite", "--out", out}),
                        "kinect_retrieval", "NiTE2");
  const auto clip = (test::source_dir() / "assets/motion/clips/p4_kick.bvh").string();
  expect_one_error_line(
      test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--depth-replay", clip, "--depth-model", missing, "--out", out}),
      "kinect_retrieval", missing);
  // a sensor runs alone: recordings given beside it are refused, not dropped unsaid
  const auto stream = (test::source_dir() / "assets/motion/streams/p5_kick.csv").string();
  expect_one_error_line(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--depth-replay", clip, "--stream", stream, "--out", out}),
                        "kinect_retrieval", "--stream and --depth-replay");
  expect_one_error_line(test::run_tool(ENGINE_KINECT_RETRIEVAL, {"--headless", "--freenect", "--simulate", clip, "--out", out}),
                        "kinect_retrieval", "--simulate and --freenect");
}
#endif

// found by a sweep (2026-12-25): results written to a full disk (`> /dev/full`) or a closed
// standard output were lost with exit 0; a tool now flushes and checks it before it exits
TEST(HostileOutputs, ResultsThatCannotBeWrittenAreAFailure) {
  const auto err = test::temp_dir() / "err.txt";
  auto rc = core::run_program(ENGINE_MOSEARCH, {"mosearch", "inspect", a_stream(), "--json"}, "/dev/full", err);
  ASSERT_TRUE(rc) << rc.error().message;
  EXPECT_EQ(*rc, 1);
  const auto text = core::read_file(err).value_or("");
  EXPECT_EQ(text.rfind("mosearch: error: writing standard output", 0), 0u) << text;
  auto fine = core::run_program(ENGINE_MOSEARCH, {"mosearch", "inspect", a_stream(), "--json"}, "/dev/null", err);
  ASSERT_TRUE(fine) << fine.error().message;
  EXPECT_EQ(*fine, 0) << core::read_file(err).value_or("");
}

// found by a sweep (2026-12-25): `--sensor-models shipped` asked for by name built an index
// without them when the assets folder had none (a warning, exit 0); by default it still does
TEST(HostileOptions, ShippedSensorModelsAskedForByNameMustBeThere) {
  const auto dir = test::temp_dir();
  std::filesystem::create_directories(dir / "assets");
  const char* before = std::getenv("ENGINE_ASSETS_DIR");
  const std::string restore = before ? before : "";
  ::setenv("ENGINE_ASSETS_DIR", (dir / "assets").c_str(), 1);  // the child inherits it
  auto named = test::run_tool(ENGINE_MOSEARCH, {"index", a_clip(), "--out", (dir / "a.idx").string(), "--trees", "2", "--sensor-models", "shipped"});
  auto by_default = test::run_tool(ENGINE_MOSEARCH, {"index", a_clip(), "--out", (dir / "b.idx").string(), "--trees", "2"});
  if (before) ::setenv("ENGINE_ASSETS_DIR", restore.c_str(), 1);
  else ::unsetenv("ENGINE_ASSETS_DIR");
  expect_refused(named, "--sensor-models shipped: " + (dir / "assets" / "sensors").string() + ": no sensor models folder", "named", 1,
                 "mosearch: error: ");
  EXPECT_FALSE(std::filesystem::exists(dir / "a.idx"));
  EXPECT_EQ(by_default.rc, 0) << by_default.err;
  EXPECT_NE(by_default.err.find("warning"), std::string::npos) << by_default.err;
}
