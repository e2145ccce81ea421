// The command line as a user meets it: exit codes, messages, JSON, trace files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "apps/media.h"
#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using habanero::test::Result;
using habanero::test::run;

fs::path scratch(const std::string& name) { return habanero::test::scratch_file("cli", name); }

TEST(Cli, SimdChoiceFromTheEnvironment) {
  // HABANERO_SIMD: 'portable' and 'auto' run (the same result: the AVX2 paths are
  // bit-identical); anything else is refused before any work, naming the variable, the value
  // and what it may be, with exit code 2 and no output file.
  const fs::path out = fs::temp_directory_path() / "habanero-simd-env.json";
  fs::remove(out);
  // Go-to-Pheromone laying a thick trail: the camera renders and perceives every step.
  const std::string args =
      "simulate --mission aggregation --fsm \"--nstates 1 --s0 5 --fov0 1 --vel0 1.0 --phe0 2\" "
      "--duration 5 --json";
  std::string scores[2];
  const char* accepted[] = {"portable", "auto"};
  for (int k = 0; k < 2; ++k) {
    setenv("HABANERO_SIMD", accepted[k], 1);
    const auto r = run(args);
    ASSERT_EQ(r.code, 0) << accepted[k] << ": " << r.out;
    scores[k] = nlohmann::json::parse(r.out)["score"].dump();
  }
  EXPECT_EQ(scores[0], scores[1]);
  setenv("HABANERO_SIMD", "avx512", 1);
  const auto bad = run(args + " --trace " + out.string());
  unsetenv("HABANERO_SIMD");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("HABANERO_SIMD='avx512'"));
  EXPECT_THAT(bad.out, HasSubstr("'auto'"));
  EXPECT_THAT(bad.out, HasSubstr("'portable'"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, SimulateJsonHasTheContractFields) {
  const auto r = run("simulate --wheels 0.1,0.1 --duration 2 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"mission", "seed", "score", "steps", "wall_seconds", "warnings",
                        "redone_substeps", "model_hash"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["steps"], 20);
  EXPECT_EQ(j["warnings"], 0);
  EXPECT_EQ(j["redone_substeps"], 0);
  EXPECT_EQ(j["mission"], "open");
}

TEST(Cli, SetChangesTheModelHash) {
  const auto a = nlohmann::json::parse(run("simulate --duration 0.1 --json").out);
  const auto b = nlohmann::json::parse(
      run("simulate --duration 0.1 --json --set epuck.wheels.radius=0.0204").out);
  EXPECT_NE(a["model_hash"], b["model_hash"]);
}

TEST(Cli, ModelHashCoversExactlyTheModelsTheProfileUses) {
  // Another floor material: the physics profile uses it, the abstract profile does not.
  const auto material = scratch("other-material.xml");
  {
    std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/floor/phormica.xml");
    std::stringstream s;
    s << in.rdbuf();
    std::string xml = s.str();
    const auto at = xml.find("per_irradiance=\"0.5\"");
    ASSERT_NE(at, std::string::npos);
    xml.replace(at, 20, "per_irradiance=\"0.4\"");
    std::ofstream(material) << xml;
  }
  const auto hash = [](const std::string& args) {
    const auto r = run("simulate --controller random-walk --duration 0.1 --json " + args);
    EXPECT_EQ(r.code, 0) << r.out;
    return nlohmann::json::parse(r.out)["model_hash"].get<std::string>();
  };
  const std::string abstract = hash("--profile abstract");
  // Not the floor material, the UV module or the camera, however given.
  EXPECT_EQ(hash("--profile abstract --material " + material.string()), abstract);
  EXPECT_EQ(hash("--profile abstract --set material.colouring.per_irradiance=0.3"), abstract);
  EXPECT_EQ(hash("--profile abstract --set camera.noise.pixel_sigma=3"), abstract);
  // The models it uses change it: epuck, physics (its control step), profile, mission, arena.
  EXPECT_NE(hash("--profile abstract --set epuck.noise.wheels=0.04"), abstract);
  EXPECT_NE(hash("--profile abstract --set physics.step.control=0.2"), abstract);
  EXPECT_NE(hash("--profile abstract --mission octagon"), abstract);
  // The physics profile uses every model, the material included.
  const std::string physics = hash("");
  EXPECT_NE(physics, abstract);
  EXPECT_NE(hash("--material " + material.string()), physics);
  EXPECT_NE(hash("--set material.colouring.per_irradiance=0.3"), physics);
}

struct BadCase {
  const char* args;
  const char* message;
};

class CliRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(CliRejects, WithMessageAndExitCode2) {
  const auto r = run(GetParam().args);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    BadInput, CliRejects,
    ::testing::Values(
        BadCase{"simulate --robots 0", "--robots"},
        BadCase{"simulate --robots x", "--robots"},
        BadCase{"simulate --duration -1", "--duration"},
        BadCase{"simulate --wheels a,b", "--wheels 'a,b': 'a' is not a number"},
        BadCase{"simulate --wheels 0.1", "expected 2 numbers"},
        BadCase{"simulate --wheels 0.5,0.5", "outside the commanded range"},
        BadCase{"simulate --pose 1,2", "--pose '1,2': expected 3 numbers"},
        BadCase{"simulate --noise maybe", "--noise"},
        BadCase{"simulate --seed -3", "--seed"},
        BadCase{"simulate --mission nowhere", "unknown mission 'nowhere' (known:"},
        BadCase{"simulate --set foo.bar=1", "'foo' is not a model"},
        BadCase{"simulate --set epuck.wheel.radius=1", "no element 'wheel'"},
        BadCase{"simulate --set epuck.body.mass=-1", "<body> attribute 'mass' = '-1' (from --set "
                                                     "epuck.body.mass): must be in [0.02, 2]"},
        BadCase{"simulate --set epuck.body.mass", "expected PATH=VALUE"},
        BadCase{"simulate --frobnicate", "frobnicate"},
        BadCase{"simulate --trace /nonexistent-dir/t.csv", "cannot write"},
        BadCase{"validate /nonexistent.xml", "nonexistent.xml"},
        BadCase{"", "subcommand"}));

TEST(Cli, JsonListsTheResolvedModelSet) {
  const auto r = run("simulate --duration 0.1 --json --profile abstract --mission stop");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  ASSERT_TRUE(j.contains("models"));
  std::vector<std::string> kinds;
  for (const auto& m : j["models"]) {
    kinds.push_back(m["model"].get<std::string>());
    EXPECT_EQ(m["hash"].get<std::string>().size(), 16u) << m.dump();
    EXPECT_TRUE(fs::exists(m["file"].get<std::string>())) << m.dump();
  }
  // The abstract profile ignores the floor material, the UV module and the camera.
  EXPECT_EQ(kinds, (std::vector<std::string>{"physics", "epuck", "profile", "mission", "arena"}));
}

TEST(Cli, TraceHasHeaderAndOneRowPerRobotPerStep) {
  const auto path = scratch("trace.csv");
  const auto r = run("simulate --mission octagon --robots 3 --duration 1 --trace " + path.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(path);
  std::string header;
  // Provenance comment lines first: the run, then one line per model file with its hash.
  std::getline(in, header);
  EXPECT_THAT(header, HasSubstr("# habanero simulate: mission octagon, profile physics, seed 1"));
  EXPECT_THAT(header, HasSubstr("model_hash "));
  int models = 0;
  while (std::getline(in, header) && header.rfind("# model ", 0) == 0) ++models;
  EXPECT_EQ(models, 8);  // physics, epuck, material, uv_module, camera, profile, mission, arena
  EXPECT_EQ(header, "t,robot,x,y,z,yaw,pitch,roll,v_left,v_right");
  int rows = 0;
  for (std::string l; std::getline(in, l);) ++rows;
  EXPECT_EQ(rows, 3 * 10);
}

TEST(Cli, FailedRunLeavesNoFileAndKeepsAnOldOne) {
  const auto path = scratch("kept.csv");
  { std::ofstream(path) << "old\n"; }
  const auto r = run("simulate --set epuck.body.mass=-1 --trace " + path.string());
  EXPECT_EQ(r.code, 2);
  std::ifstream in(path);
  std::string l;
  std::getline(in, l);
  EXPECT_EQ(l, "old");
  for (const auto& e : fs::directory_iterator(path.parent_path())) {
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp-")));
  }
}

TEST(Cli, InterruptedRunLeavesNoHalfWrittenTrace) {
  const auto path = scratch("interrupted.csv");
  fs::remove(path);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stderr);
    execl(HABANERO_BINARY, HABANERO_BINARY, "simulate", "--mission", "octagon", "--duration",
          "100000", "--trace", path.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the run is writing its temporary trace, then interrupt it.
  const auto tmp = path.string() + ".tmp-" + std::to_string(pid);
  for (int i = 0; i < 500 && !fs::exists(tmp); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(tmp));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tmp));
}

TEST(Cli, ValidateReportsEveryProblemWithLines) {
  const auto path = scratch("bad-epuck.xml");
  {
    std::ofstream out(path);
    out << "<epuck>\n"
           "  <body mass=\"-1\" radius=\"0.035\" height=\"0.045\" clearance=\"0.002\"\n"
           "        com_height=\"0.0155\" ixx=\"1e-4\" iyy=\"1e-4\" izz=\"1e-4\"/>\n"
           "  <wheels radius=\"0.0205\"/>\n"
           "  <gearbox/>\n"
           "</epuck>\n";
  }
  const auto r = run("validate " + path.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("bad-epuck.xml:2: <body> attribute 'mass' = '-1': must be in [0.02, 2]"));
  EXPECT_THAT(r.out, HasSubstr("bad-epuck.xml:4: <wheels> is missing required attribute 'separation'"));
  EXPECT_THAT(r.out, HasSubstr("bad-epuck.xml:5: unknown element <gearbox>"));
  EXPECT_THAT(r.out, HasSubstr("is missing required element <proximity>"));
}

double coloured_area(const std::string& uv) {
  const auto r = run("simulate --wheels 0.1,0.1 --duration 10 --json --uv " + uv);
  EXPECT_EQ(r.code, 0) << r.out;
  return nlohmann::json::parse(r.out)["floor_coloured_area_m2"].get<double>();
}

TEST(Cli, ThickTrailsColourMoreFloorThanThinOnesAndNoneNothing) {
  const double thick = coloured_area("thick"), thin = coloured_area("thin");
  EXPECT_GT(thick, 0.0);
  EXPECT_GT(thin, 0.0);
  EXPECT_GT(thick, thin);
  EXPECT_EQ(coloured_area("none"), 0.0);
  // A 1 m straight trail: the visible area is its length times its visible width.
  EXPECT_GT(thick, 0.05);
  EXPECT_LT(thick, 0.15);
}

TEST(Cli, UvForSwitchesTheModuleOff) {
  const auto all = nlohmann::json::parse(
      run("simulate --wheels 0.1,0.1 --duration 10 --json --uv thick").out);
  const auto early = nlohmann::json::parse(
      run("simulate --wheels 0.1,0.1 --duration 10 --json --uv thick --uv-for 3").out);
  EXPECT_LT(early["floor_coloured_area_m2"].get<double>(),
            0.5 * all["floor_coloured_area_m2"].get<double>());
}

TEST(Cli, FloorOutCameraDumpSnapshotAndVideoAreWritten) {
  const auto dir = scratch("pictures");
  fs::remove_all(dir);
  const auto r = run("simulate --mission decision-making --fsm '--nstates 1 --s0 0 --rwm0 5 "
                     "--phe0 2' --duration 2 --floor-out " + (dir.string() + "-floor.png") +
                     " --camera-dump " + dir.string() + " --camera-every 5 --snapshot " +
                     (dir.string() + "-snap.png") + " --video " + (dir.string() + ".mp4"));
  ASSERT_EQ(r.code, 0) << r.out;
  int images = 0;
  for (const auto& e : fs::directory_iterator(dir)) images += e.path().extension() == ".png";
  EXPECT_EQ(images, 4);  // steps 5, 10, 15, 20
  std::ifstream provenance(dir / "provenance.txt");
  std::string first;
  std::getline(provenance, first);
  EXPECT_THAT(first, HasSubstr("# habanero simulate: mission decision-making, profile physics"));
  for (const char* suffix : {"-floor.png", "-snap.png", ".mp4"}) {
    EXPECT_GT(fs::file_size(dir.string() + suffix), 1000u) << suffix;
  }
  // The PNGs say what made them: a tEXt chunk right after IHDR, with a valid CRC-32.
  for (const std::string& file : {dir.string() + "-floor.png", dir.string() + "-snap.png",
                                 (dir / "robot0-step000005.png").string()}) {
    std::ifstream in(file, std::ios::binary);
    const std::string png((std::istreambuf_iterator<char>(in)), {});
    ASSERT_GT(png.size(), 41u) << file;
    const auto be32 = [&](std::size_t at) {
      std::uint32_t v = 0;
      for (int k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(png[at + k]);
      return v;
    };
    const std::size_t at = 33;  // signature 8 + IHDR 25
    const std::uint32_t length = be32(at);
    ASSERT_EQ(png.substr(at + 4, 4), "tEXt") << file;
    const std::string data = png.substr(at + 8, length);
    EXPECT_EQ(data.substr(0, 8), std::string("Comment\0", 8)) << file;
    EXPECT_THAT(data, HasSubstr("# habanero simulate: mission decision-making, profile physics")) << file;
    EXPECT_THAT(data, HasSubstr("# model epuck ")) << file;
    const auto crc = crc32(0L, reinterpret_cast<const Bytef*>(png.data() + at + 4), length + 4);
    EXPECT_EQ(be32(at + 8 + length), static_cast<std::uint32_t>(crc)) << file;
  }
  // So does the video: moov, the last top-level box, ends in udta > \xA9cmt, and every
  // top-level box's size adds up to the file's.
  std::ifstream in(dir.string() + ".mp4", std::ios::binary);
  const std::string mp4((std::istreambuf_iterator<char>(in)), {});
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(mp4[at + k]);
    return v;
  };
  std::size_t at = 0, moov = std::string::npos;
  while (at + 8 <= mp4.size()) {
    if (mp4.substr(at + 4, 4) == "moov") moov = at;
    ASSERT_GE(be32(at), 8u);
    at += be32(at);
  }
  EXPECT_EQ(at, mp4.size());
  ASSERT_NE(moov, std::string::npos);
  const auto udta = mp4.rfind("udta");
  ASSERT_NE(udta, std::string::npos);
  EXPECT_EQ(udta - 4 + be32(udta - 4), mp4.size());
  EXPECT_EQ(mp4.substr(udta + 8, 4), "\xA9" "cmt");
  const std::string comment = mp4.substr(udta + 16);
  EXPECT_EQ(comment.size(), (static_cast<unsigned char>(mp4[udta + 12]) << 8 |
                             static_cast<unsigned char>(mp4[udta + 13])));
  EXPECT_THAT(comment, HasSubstr("# habanero simulate: mission decision-making, profile physics"));
  EXPECT_THAT(comment, HasSubstr("model_hash "));
}

// Videos are H.264 where OpenCV has an encoder (Debian's has), MPEG-4 Part 2 with a warning
// otherwise (HABANERO_VIDEO_CODEC names a code OpenCV cannot write here); a progress line says
// how far the video is (--quiet: none); pictures have a legend panel right of the arena.
TEST(Cli, VideoCodecProgressAndLegend) {
  const auto dir = scratch("codec");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string run_args =
      "simulate --mission stop --fsm '--nstates 1 --s0 0 --rwm0 5 --phe0 2' --duration 2 ";
  const auto contains = [](const fs::path& file, const std::string& what) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    return bytes.find(what) != std::string::npos;
  };
  const auto plain = run(run_args + "--video " + (dir / "h264.mp4").string());
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_THAT(plain.out, HasSubstr("simulate: video, step 20/20"));
  if (plain.out.find("cannot encode 'avc1'") == std::string::npos) {
    EXPECT_TRUE(contains(dir / "h264.mp4", "avc1")) << "an H.264 sample entry";
  } else {
    EXPECT_TRUE(contains(dir / "h264.mp4", "mp4v"));
  }
  setenv("HABANERO_VIDEO_CODEC", "zzzz", 1);
  const auto fallback = run(run_args + "--quiet --video " + (dir / "fallback.mp4").string() +
                            " --snapshot " + (dir / "snap.png").string());
  unsetenv("HABANERO_VIDEO_CODEC");
  ASSERT_EQ(fallback.code, 0) << fallback.out;
  EXPECT_THAT(fallback.out, HasSubstr("cannot encode 'zzzz'; writing MPEG-4 Part 2 (mp4v)"));
  EXPECT_THAT(fallback.out, ::testing::Not(HasSubstr("simulate: video, step")));
  EXPECT_TRUE(contains(dir / "fallback.mp4", "mp4v"));
  // Only the three outputs: the failed attempt's temporary is gone.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 3);
  // The legend: 230 px right of the arena (STOP's arena is 480 px wide at 400 px/m), its light
  // background with dark text in it.
  const auto png = habanero::test::run_shell(
      "python3 -c \"import struct,sys; d=open('" + (dir / "snap.png").string() +
      "','rb').read(); print(struct.unpack('>II', d[16:24]))\"");
  EXPECT_THAT(png.out, HasSubstr("(710, 680)")) << png.out;
}

// A reader of stderr that goes away (`| head`) kills the program with SIGPIPE; the video's
// temporary goes with it.
TEST(Cli, ClosedPipeLeavesNoTemporary) {
  const auto dir = scratch("pipe");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto r = habanero::test::run_shell(
      std::string(HABANERO_BINARY) + " simulate --mission stop --duration 3 --video " +
      (dir / "v.mp4").string() + " 2>&1 | head -c 1 > /dev/null; echo done");
  EXPECT_THAT(r.out, HasSubstr("done"));
  for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left: " << e.path();
}

TEST(Cli, Mp4CommentGoesOnlyWhereTheLayoutAllows) {
  using habanero::app::add_mp4_comment;
  const auto box = [](const std::string& type, const std::string& content) {
    std::string b(4, '\0');
    const auto n = static_cast<std::uint32_t>(8 + content.size());
    for (int k = 0; k < 4; ++k) b[k] = static_cast<char>(n >> (8 * (3 - k)));
    return b + type + content;
  };
  const auto bytes = [](const std::string& s) { return std::vector<unsigned char>(s.begin(), s.end()); };
  const std::string ftyp = box("ftyp", "isom0000"), mdat = box("mdat", "frames"),
                    moov = box("moov", box("mvhd", "header"));
  // moov last: the comment is appended inside it and its size grows by the udta box's.
  auto good = bytes(ftyp + mdat + moov);
  ASSERT_TRUE(add_mp4_comment(good, "made by a test"));
  const std::string udta = box("udta", box("\xA9" "cmt", std::string("\0\x0e\0\0", 4) + "made by a test"));
  EXPECT_EQ(std::string(good.begin(), good.end()),
            ftyp + mdat + box("moov", box("mvhd", "header") + udta));
  // moov before mdat (a "fast start" file): growing moov would shift the samples; unchanged.
  auto fast = bytes(ftyp + moov + mdat);
  EXPECT_FALSE(add_mp4_comment(fast, "x"));
  EXPECT_EQ(fast, bytes(ftyp + moov + mdat));
  // Not an MP4 (a size past the end, no moov, too short): unchanged.
  for (std::string bad : {ftyp + mdat, std::string("\0\0\0\x40moov"), std::string("moo")}) {
    auto b = bytes(bad);
    EXPECT_FALSE(add_mp4_comment(b, "x"));
    EXPECT_EQ(b, bytes(bad));
  }
}

TEST(Cli, FsmErrorsGiveTheirPositionAndExitCode2) {
  const auto r = run("simulate --fsm '--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 3 --c0x0 4 "
                     "--p0x0 0.5 --s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.5'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("token 9 ('--n0x0'"));
  EXPECT_THAT(r.out, HasSubstr("destination 3 out of range"));
}

TEST(Cli, MissionJsonSaysWhetherToMinimiseOrMaximise) {
  const auto a = nlohmann::json::parse(
      run("simulate --mission aggregation --controller random-walk --duration 5 --json").out);
  EXPECT_EQ(a["sense"], "minimise");
  EXPECT_DOUBLE_EQ(a["cost"].get<double>(), a["score"].get<double>());
  const auto d = nlohmann::json::parse(
      run("simulate --mission decision-making --controller random-walk --duration 5 --json").out);
  EXPECT_EQ(d["sense"], "maximise");
  EXPECT_DOUBLE_EQ(d["cost"].get<double>(), -d["score"].get<double>());
}

TEST(Cli, AbstractProfileRunsTheSameFsmStrings) {
  const std::string fsm =
      "'--nstates 2 --s0 0 --rwm0 20 --phe0 2 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.5 --f0x0 1 "
      "--s1 5 --fov1 1 --vel1 1.0 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.1'";
  for (const char* profile : {"physics", "abstract"}) {
    const auto r = run(std::string("simulate --mission aggregation --duration 10 --json --fsm ") +
                       fsm + " --profile " + profile);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(nlohmann::json::parse(r.out)["profile"], profile);
  }
  EXPECT_EQ(run("simulate --profile nowhere").code, 2);
}

std::string without_wall_column(const fs::path& csv) {
  std::ifstream in(csv);
  std::string out;
  for (std::string l; std::getline(in, l);) out += l.substr(0, l.rfind(',')) + "\n";
  return out;
}

TEST(Cli, EvaluateGivesTheSameCsvWithOneAndTwoThreads) {
  const auto controllers = scratch("controllers.txt");
  {
    std::ofstream out(controllers);
    out << "# a comment line\n\nrandom-walk\n"
           "--nstates 1 --s0 0 --rwm0 10 --phe0 2  # explores laying a thick trail\n"
           "--nstates 2 --s0 0 --rwm0 20 --phe0 1 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.3 --f0x0 1 "
           "--s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.05\n";
  }
  const auto a = scratch("eval-j1.csv"), b = scratch("eval-j2.csv");
  const std::string common = "evaluate --mission aggregation --duration 5 --quiet --controllers " +
                             controllers.string() + " --seeds 3..5 ";
  ASSERT_EQ(run(common + "-j 1 --out " + a.string()).code, 0);
  ASSERT_EQ(run(common + "-j 2 --out " + b.string()).code, 0);
  const auto ja = without_wall_column(a), jb = without_wall_column(b);
  EXPECT_EQ(ja, jb);
  EXPECT_THAT(ja, HasSubstr("label,controller,seed,score,cost,warnings,mission,profile,"
                            "model_hash\nline3,0,3,"));
  EXPECT_EQ(std::count(ja.begin(), ja.end(), '\n'), 1 + 3 * 3);
}

// One CSV line split at its commas (evaluate's fields hold none).
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) out.push_back(f);
  return out;
}

std::vector<std::vector<std::string>> csv_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::vector<std::vector<std::string>> rows;
  for (std::string l; std::getline(in, l);) rows.push_back(fields(l));
  return rows;
}

TEST(Cli, EvaluateLabelsItsRowsAndRecordsMissionProfileAndModelHash) {
  const auto dir = scratch("labelled");
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    // A network file of evaluate's nn: lines (427 weights).
    std::ofstream net(dir / "net.nn");
    net << "habanero-evopheromone-network 1\n";
    for (int i = 0; i < 427; ++i) net << (i % 7 == 0 ? "0.5\n" : "-0.25\n");
  }
  const std::string fsm = "--nstates 1 --s0 0 --rwm0 10 --phe0 2";
  {
    std::ofstream list(dir / "controllers.txt");
    list << "# labelled and plain lines\n"
         << "rw: random-walk\n"
         << "hand.v2: " << fsm << "  # a comment\n"
         << fsm << "\n"
         << "evo_1: nn:net.nn\n"
         << "nn:net.nn\n"
         << "nn: net.nn\n";
  }
  const auto csv = dir / "out.csv";
  const auto r = run("evaluate --mission aggregation --profile abstract --duration 3 --quiet "
                     "--seeds 7..8 -j 2 --controllers " + (dir / "controllers.txt").string() +
                     " --out " + csv.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto rows = csv_rows(csv);
  ASSERT_EQ(rows.size(), 1u + 6 * 2);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"label", "controller", "seed", "score", "cost",
                                               "warnings", "mission", "profile", "model_hash",
                                               "wall_seconds"}));
  const std::vector<std::string> labels = {"rw", "hand.v2", "line4", "evo_1", "line6", "line7"};
  const auto hash = nlohmann::json::parse(
      run("simulate --mission aggregation --profile abstract --duration 3 --json").out)["model_hash"]
                        .get<std::string>();
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::size_t c = (i - 1) / 2;
    ASSERT_EQ(rows[i].size(), 10u) << i;
    EXPECT_EQ(rows[i][0], labels[c]) << i;
    EXPECT_EQ(rows[i][1], std::to_string(c)) << i;
    EXPECT_EQ(rows[i][2], (i - 1) % 2 == 0 ? "7" : "8") << i;
    EXPECT_EQ(rows[i][6], "aggregation") << i;
    EXPECT_EQ(rows[i][7], "abstract") << i;
    EXPECT_EQ(rows[i][8], hash) << i;
  }
  // A label changes nothing but the label: the labelled and plain lines score alike.
  EXPECT_EQ(rows[3][3], rows[5][3]);   // hand.v2 and line4, seed 7
  EXPECT_EQ(rows[7][3], rows[9][3]);   // evo_1 and line6, seed 7
  EXPECT_EQ(rows[9][3], rows[11][3]);  // nn:net.nn and nn: net.nn
  // The score is simulate's.
  const auto sim = nlohmann::json::parse(
      run("simulate --mission aggregation --profile abstract --duration 3 --seed 8 --json --fsm '" +
          fsm + "'").out);
  EXPECT_EQ(std::stod(rows[4][3]), sim["score"].get<double>());

  // A label used twice, or naming nothing, is refused with its line.
  { std::ofstream(dir / "twice.txt") << "a: random-walk\n\nline4: random-walk\nrandom-walk\n"; }
  auto bad = run("evaluate --mission aggregation --seeds 1..1 --controllers " +
                 (dir / "twice.txt").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("twice.txt:4: label 'line4' is already the label of line 3"));
  { std::ofstream(dir / "twice.txt") << "a: random-walk\nb: random-walk\na: random-walk\n"; }
  bad = run("evaluate --mission aggregation --seeds 1..1 --controllers " +
            (dir / "twice.txt").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("twice.txt:3: label 'a' is already the label of line 1"));
  { std::ofstream(dir / "empty.txt") << "random-walk\nlonely:  # nothing\n"; }
  bad = run("evaluate --mission aggregation --seeds 1..1 --controllers " +
            (dir / "empty.txt").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("empty.txt:2:"));
  { std::ofstream(dir / "badfsm.txt") << "random-walk\nx: --nstates 1 --s0 9 --phe0 0\n"; }
  bad = run("evaluate --mission aggregation --seeds 1..1 --controllers " +
            (dir / "badfsm.txt").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("badfsm.txt:2: FSM string"));
}

TEST(Cli, EvaluateCapsJobsAndSurvivesThreadsTheSystemRefuses) {
  const auto controllers = scratch("jobs-controllers.txt");
  { std::ofstream(controllers) << "random-walk\n"; }
  const std::string common = "evaluate --mission stop --profile abstract --duration 1 --quiet "
                             "--seeds 1..300 --controllers " + controllers.string();
  for (const char* jobs : {"1024", "257", "0"}) {
    const auto r = run(common + " -j " + jobs);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_THAT(r.out, HasSubstr(std::string("-j ") + jobs + ": parallel runs must be 1 .. 256"));
  }
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the address sanitizer reserves more address space than the limit below";
#else
  // Too little address space for 250 threads' stacks: the threads that start do the work, with a
  // warning, and the CSV is the one of -j 1.
  const auto one = scratch("jobs-1.csv"), many = scratch("jobs-250.csv");
  ASSERT_EQ(run(common + " -j 1 --out " + one.string()).code, 0);
  // The limit applies to the shell that runs the program, and so to the program.
  const auto r = run(common + " -j 250 --out " + many.string(), "ulimit -v 1000000 && exec ");
  EXPECT_EQ(r.code, 0) << r.out;
  const std::string& out = r.out;
  EXPECT_THAT(out, HasSubstr("evaluate: warning: -j 250: the system refused to start thread"));
  EXPECT_EQ(without_wall_column(one), without_wall_column(many));
#endif
}

TEST(Cli, EvaluateRejectsABadControllerLineWithItsLineNumber) {
  const auto controllers = scratch("bad-controllers.txt");
  { std::ofstream(controllers) << "random-walk\n# fine\n--nstates 1 --s0 9 --phe0 0\n"; }
  const auto out = scratch("never.csv");
  fs::remove(out);
  const auto r = run("evaluate --mission aggregation --seeds 1..2 --controllers " +
                     controllers.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("bad-controllers.txt:3: FSM string"));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("evaluate --mission aggregation --controllers " + controllers.string() +
                " --seeds 5..2").code, 2);
}

TEST(Cli, EvaluateKeepsSixtyFourBitSeedsExact) {
  // A design's instances are 64-bit seeds; parsed as doubles they would round to other runs.
  const auto controllers = scratch("rw-controllers.txt");
  { std::ofstream(controllers) << "random-walk\n"; }
  const auto out = scratch("big-seed.csv");
  const auto r = run("evaluate --mission aggregation --profile abstract --duration 1 --quiet "
                     "--seeds 2890028028148083096..2890028028148083097 --controllers " +
                     controllers.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out);
  const std::string csv((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(csv, HasSubstr("\nline1,0,2890028028148083096,"));
  EXPECT_THAT(csv, HasSubstr("\nline1,0,2890028028148083097,"));
  for (const char* bad : {"18446744073709551616..18446744073709551616", "1e3..1e4", "-1..2",
                          "0..18446744073709551615", "1..x"}) {
    const auto rb = run(std::string("evaluate --mission aggregation --seeds ") + bad +
                        " --controllers " + controllers.string());
    EXPECT_EQ(rb.code, 2) << bad;
    EXPECT_THAT(rb.out, HasSubstr("--seeds")) << bad;
  }
}

TEST(Cli, TargetRunnerPrintsOnlyTheCost) {
  // irace parses every token of stdout as a number: nothing else may be printed there.
  const std::string cmd = std::string(HABANERO_BINARY) +
                          " target-runner --mission aggregation --profile abstract --duration 5 "
                          "-- 12 3 77 - --nstates 1 --s0 0 --rwm0 20 --phe0 2 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[256];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  ASSERT_EQ(WEXITSTATUS(pclose(p)), 0);
  std::istringstream tokens(out);
  double cost = 0;
  std::string extra;
  ASSERT_TRUE(static_cast<bool>(tokens >> cost)) << out;
  EXPECT_FALSE(static_cast<bool>(tokens >> extra)) << out;
  EXPECT_GT(cost, 0.0);  // aggregation: the sum of mean distances
  // The instance argument names the mission; the seed is the run's seed.
  const auto again = run("target-runner --profile abstract --duration 5 -- 1 1 77 aggregation "
                         "--nstates 1 --s0 0 --rwm0 20 --phe0 2");
  EXPECT_EQ(std::stod(again.out), cost);
}

TEST(Cli, TargetRunnerErrorsGoToStderrWithNonZeroExit) {
  const auto bad_fsm = run("target-runner --profile abstract -- 1 1 5 aggregation --nstates 1 --s0 9");
  EXPECT_EQ(bad_fsm.code, 2);
  EXPECT_THAT(bad_fsm.out, HasSubstr("behaviour id 9 out of range"));
  EXPECT_EQ(run("target-runner -- 1 1").code, 2);
  EXPECT_EQ(run("target-runner -- 1 1 x aggregation --nstates 1 --s0 1 --phe0 0").code, 2);
}

TEST(Cli, IraceSetupWritesAScenarioForStockIrace) {
  const auto dir = scratch("irace-setup");
  fs::remove_all(dir);
  ASSERT_EQ(run("irace-setup --mission stop --out " + dir.string() + " --budget 5000").code, 0);
  std::ifstream params(dir / "parameters.txt");
  int lines = 0, vel = 0;
  for (std::string l; std::getline(params, l);) {
    if (l.empty() || l[0] == '#') continue;
    ++lines;
    vel += l.rfind("VEL", 0) == 0;
  }
  EXPECT_EQ(lines, 109);
  EXPECT_EQ(vel, 4);
  std::ifstream scenario(dir / "scenario.txt");
  std::stringstream sc;
  sc << scenario.rdbuf();
  EXPECT_THAT(sc.str(), HasSubstr("maxExperiments = 5000"));
  EXPECT_THAT(sc.str(), ::testing::Not(HasSubstr("dependencyFile")));
  EXPECT_TRUE((fs::status(dir / "target-runner").permissions() & fs::perms::owner_exec) !=
              fs::perms::none);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kDesign =
    " design --mission aggregation --budget 1008 --seed 5 --profile abstract --duration 5 "
    "--quiet ";

TEST(Cli, DesignIsTheSameWithOneAndTwoThreads) {
  const auto a = scratch("design-j1"), b = scratch("design-j2");
  fs::remove_all(a);
  fs::remove_all(b);
  const auto ra = run(kDesign + "-j 1 --out " + a.string());
  const auto rb = run(kDesign + "-j 2 --out " + b.string());
  ASSERT_EQ(ra.code, 0) << ra.out;
  ASSERT_EQ(rb.code, 0) << rb.out;
  EXPECT_EQ(slurp(a / "evaluations.csv"), slurp(b / "evaluations.csv"));
  EXPECT_EQ(slurp(a / "best.txt"), slurp(b / "best.txt"));
  // Budget never exceeded; the best is an FSM the simulator accepts.
  const auto ev = slurp(a / "evaluations.csv");
  EXPECT_LE(std::count(ev.begin(), ev.end(), '\n') - 1, 1008);
  std::ifstream best(a / "best.txt");
  std::string comment, fsm;
  std::getline(best, comment);
  std::getline(best, fsm);
  EXPECT_EQ(run("simulate --mission aggregation --profile abstract --duration 5 --fsm '" + fsm +
                "'").code, 0);
  // An existing design is not overwritten.
  EXPECT_EQ(run(kDesign + "--out " + a.string()).code, 2);
}

TEST(Cli, DesignKilledMidWayAndResumedEndsWithTheSameEvaluationLog) {
  const auto whole = scratch("design-whole"), cut = scratch("design-cut");
  fs::remove_all(whole);
  fs::remove_all(cut);
  ASSERT_EQ(run(kDesign + "-j 2 --out " + whole.string()).code, 0);
  // Start the same design and kill it hard once it has logged some evaluations.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + HABANERO_BINARY + kDesign + "-j 2 --out " + cut.string())
              .c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto journal = cut / "journal.csv";
  for (int i = 0; i < 1000; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (fs::exists(journal) && fs::file_size(journal) > 4000) break;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the design finished before it could be killed";
  EXPECT_FALSE(fs::exists(cut / "evaluations.csv"));
  const auto r = run("design --quiet -j 1 --resume " + cut.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("evaluations replayed from the journal"));
  EXPECT_EQ(slurp(whole / "evaluations.csv"), slurp(cut / "evaluations.csv"));
  EXPECT_EQ(slurp(whole / "best.txt"), slurp(cut / "best.txt"));
}

TEST(Cli, EvoPheromoneDesignIsThreadIndependentAndItsNetworkRuns) {
  const std::string evo =
      " design --mission aggregation --method evopheromone --budget 2000 --seed 4 --profile "
      "abstract --duration 3 --quiet ";
  const auto a = scratch("evo-j1"), b = scratch("evo-j2");
  fs::remove_all(a);
  fs::remove_all(b);
  ASSERT_EQ(run(evo + "-j 1 --out " + a.string()).code, 0);
  ASSERT_EQ(run(evo + "-j 2 --out " + b.string()).code, 0);
  EXPECT_EQ(slurp(a / "evaluations.csv"), slurp(b / "evaluations.csv"));
  EXPECT_EQ(slurp(a / "best.nn"), slurp(b / "best.nn"));
  const auto ev = slurp(a / "evaluations.csv");
  EXPECT_EQ(std::count(ev.begin(), ev.end(), '\n') - 1, 2000);  // 2 generations of 100 x 10
  const auto r = run("simulate --mission aggregation --profile abstract --duration 5 --json --nn " +
                     (a / "best.nn").string());
  ASSERT_EQ(r.code, 0) << r.out;
  // A damaged network file is rejected with its line.
  const auto bad = scratch("bad.nn");
  { std::ofstream(bad) << "habanero-evopheromone-network 1\n0.5\n7\n"; }
  const auto rb = run("simulate --nn " + bad.string());
  EXPECT_EQ(rb.code, 2);
  EXPECT_THAT(rb.out, HasSubstr("bad.nn:3:"));

  // evaluate takes networks as nn:PATH lines, relative to the controllers file, and scores
  // them as simulate --nn does.
  const auto list = a / "controllers.txt";
  { std::ofstream(list) << "# the design's network\nnn:best.nn\nrandom-walk\n"; }
  const auto csv = a / "assess.csv";
  const auto re = run("evaluate --mission aggregation --profile abstract --duration 5 --seeds 1..1 "
                      "--controllers " + list.string() + " --out " + csv.string());
  ASSERT_EQ(re.code, 0) << re.out;
  const auto rows = slurp(csv);
  const auto score = nlohmann::json::parse(r.out)["score"].get<double>();
  const auto line = rows.substr(rows.find('\n') + 1);
  // label,controller,seed,score,...
  EXPECT_THAT(line, ::testing::StartsWith("line2,0,1,")) << rows;
  std::size_t at = 0;
  for (int k = 0; k < 3; ++k) at = line.find(',', at) + 1;
  EXPECT_EQ(std::stod(line.substr(at)), score) << rows;
  // A bad network line names the controllers file's line and the network's.
  { std::ofstream(list) << "random-walk\nnn:" << bad.string() << "\n"; }
  const auto rbad = run("evaluate --mission aggregation --seeds 1..1 --controllers " + list.string());
  EXPECT_EQ(rbad.code, 2);
  EXPECT_THAT(rbad.out, HasSubstr("controllers.txt:2:"));
  EXPECT_THAT(rbad.out, HasSubstr("bad.nn:3:"));
  { std::ofstream(list) << "random-walk\n\nnn:  \n"; }
  const auto rnone = run("evaluate --mission aggregation --seeds 1..1 --controllers " + list.string());
  EXPECT_EQ(rnone.code, 2);
  EXPECT_THAT(rnone.out, HasSubstr("controllers.txt:3: nn: needs a network file"));
}

TEST(Cli, DesignRejectsTooSmallABudgetAndUnknownMethods) {
  const auto d = scratch("design-bad");
  fs::remove_all(d);
  auto r = run("design --mission stop --budget 100 --out " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("below irace's minimum"));
  r = run("design --mission stop --method neat --out " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(run("design --resume /nonexistent-design").code, 2);
}

TEST(Cli, ValidateAcceptsTheShippedModels) {
  const auto r = run(std::string("validate ") + HABANERO_MODELS_DIR + "/epuck.xml " +
                     HABANERO_MODELS_DIR + "/missions/octagon.xml");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("octagon.xml: ok"));
}

}  // namespace
