// `graspcue grasp` end to end: the contract's fields, byte-identical repeats, and the bad-input
// rule (exit 2, one line on stderr naming the flag and the problem, nothing on stdout).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>

#include "tests/support/run_binary.h"

namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  static const fs::path dir = [] {
    std::string tmpl = (fs::temp_directory_path() / "graspcue_grasp_cli_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    return fs::path(tmpl);
  }();
  return dir;
}

// exit code (`code`), stdout, stderr
using CliRun = graspcue::testing::ProcessResult;

CliRun run(const std::string& args) { return graspcue::testing::run_shell(args); }

TEST(GraspCli, ContractFieldsAndByteIdenticalRepeats) {
  const std::string args =
      "grasp --object box --fingers 2 --orientation 37 --pose 0.03,-0.02,10 "
      "--seed 5 --json";
  const CliRun a = run(args);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(std::count(a.out.begin(), a.out.end(), '\n'), 1) << a.out;
  const nlohmann::json j = nlohmann::json::parse(a.out);
  for (const char* key :
       {"object", "fingers", "initial_orientation_deg", "final_orientation_deg", "mu0", "probes",
        "stable", "object_displacement_m", "sim_steps", "contacts"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j.at("object"), "box");
  EXPECT_EQ(j.at("fingers"), 2);
  EXPECT_DOUBLE_EQ(j.at("initial_orientation_deg").get<double>(), 37.0);
  EXPECT_GE(j.at("probes").get<int>(), 1);
  EXPECT_TRUE(j.at("stable").get<bool>());
  EXPECT_LT(j.at("mu0").get<double>(), 0.1);
  EXPECT_EQ(j.at("sim_warning"), "");  // a healthy simulation
  const double final_deg = j.at("final_orientation_deg").get<double>();
  EXPECT_GE(final_deg, 0.0);
  EXPECT_LT(final_deg, 360.0);
  ASSERT_EQ(j.at("contacts").size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const auto& c = j.at("contacts")[i];
    EXPECT_EQ(c.at("finger"), static_cast<int>(i));
    EXPECT_EQ(c.at("position").size(), 3u);
    EXPECT_EQ(c.at("normal").size(), 3u);
  }
  const CliRun b = run(args);
  EXPECT_EQ(b.code, 0);
  EXPECT_EQ(a.out, b.out);  // the same command twice prints the same bytes
}

TEST(GraspCli, ThreeFingersOnTheTriangle) {
  const CliRun r = run("grasp --object triangle --fingers 3 --orientation 100 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("contacts").size(), 3u);
  EXPECT_LT(j.at("mu0").get<double>(), 0.15);
}

// The configured set-up is the one used: every reading lies at the fingertip centres' height
// (docs/physics.md, "Touch and the tactile sensor"), 2 cm by default and 3 cm when asked, and a
// wider opening grasps the same box just as well.
TEST(GraspCli, TheFingertipsGraspAtTheConfiguredHeight) {
  for (const auto& [flags, height] :
       {std::pair<std::string, double>{"", 0.02}, {" --tip-height 0.03 --open-radius 0.1", 0.03}}) {
    const CliRun r = run("grasp --object box --fingers 2 --orientation 61 --json" + flags);
    ASSERT_EQ(r.code, 0) << flags << "\n" << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("stable").get<bool>()) << r.out;
    EXPECT_LT(j.at("mu0").get<double>(), 0.1) << r.out;
    for (const auto& c : j.at("contacts")) {
      EXPECT_NEAR(c.at("position")[2].get<double>(), height, 0.001) << flags << "\n" << r.out;
    }
  }
}

// A mesh file goes through the convex-hull path: an OBJ of the 8 x 5 x 4 cm box (in mm, scaled)
// must grasp like the built-in box, square to its faces.
void write_box_mm_obj() {
  std::ofstream obj(scratch() / "box_mm.obj");
  obj << "v -40 -25 0\nv 40 -25 0\nv 40 25 0\nv -40 25 0\n"
         "v -40 -25 40\nv 40 -25 40\nv 40 25 40\nv -40 25 40\n"
         "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
         "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
}

TEST(GraspCli, MeshBoxIsGraspedLikeTheBuiltInBox) {
  write_box_mm_obj();
  const CliRun r = run("grasp --object '" + (scratch() / "box_mm.obj").string() +
                       "' --scale 0.001 --fingers 2 --orientation 61 --pose 0.01,0.02,0 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("stable").get<bool>()) << r.out;
  EXPECT_LT(j.at("mu0").get<double>(), 0.1) << r.out;
  const double theta = j.at("final_orientation_deg").get<double>();
  EXPECT_LT(std::min(std::fmod(theta, 90.0), 90.0 - std::fmod(theta, 90.0)), 5.0) << r.out;
}

// A far-from-convex mesh is simulated as its convex decomposition: the thumb, coming down the
// notch of a U block, touches the notch floor (y = +0.5 cm), not the hull's face across the
// opening (y = +2.5 cm), and the grasp across the base is stable.
TEST(GraspCli, UBlockMeshThumbTouchesTheNotchFloor) {
  {
    std::ofstream obj(scratch() / "u_block.obj");
    // The U outline (cm, counterclockwise), extruded 3 cm; caps as six triangles.
    const double xy[8][2] = {{-3, -2.5}, {3, -2.5},   {3, 2.5},    {1.5, 2.5},
                             {1.5, 0.5}, {-1.5, 0.5}, {-1.5, 2.5}, {-3, 2.5}};
    for (int z : {0, 3}) {
      for (const auto& p : xy) obj << "v " << p[0] << " " << p[1] << " " << z << "\n";
    }
    for (int i = 0; i < 8; ++i) {
      const int j = (i + 1) % 8;
      obj << "f " << i + 1 << " " << j + 1 << " " << j + 9 << " " << i + 9 << "\n";
    }
    const int caps[6][3] = {{0, 1, 4}, {0, 4, 5}, {1, 2, 3}, {1, 3, 4}, {0, 5, 6}, {0, 6, 7}};
    for (const auto& t : caps) {
      obj << "f " << t[0] + 9 << " " << t[1] + 9 << " " << t[2] + 9 << "\n";
      obj << "f " << t[2] + 1 << " " << t[1] + 1 << " " << t[0] + 1 << "\n";
    }
  }
  const CliRun r = run("grasp --object '" + (scratch() / "u_block.obj").string() +
                       "' --scale 0.01 --fingers 2 --orientation 90 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("stable").get<bool>()) << r.out;
  EXPECT_LT(j.at("mu0").get<double>(), 0.1) << r.out;
  const auto& contacts = j.at("contacts");
  ASSERT_EQ(contacts.size(), 2u) << r.out;
  EXPECT_NEAR(contacts[0].at("position")[1].get<double>(), 0.005, 0.002) << r.out;
  EXPECT_NEAR(contacts[1].at("position")[1].get<double>(), -0.025, 0.002) << r.out;
}

// A start configuration on the command line: the hand stands at the pose plus --offset and the
// fingers start at --azimuths (the JSON says so); with the hand 1 cm off the box's centre along y
// the two fingers at 0 and 180 deg touch the faces on the line y = 1 cm, antipodal at once.
TEST(GraspCli, AStartConfigurationMovesTheHandAndTheFingers) {
  const CliRun r =
      run("grasp --object box --fingers 2 --orientation 0 --pose 0.01,0,0 --offset 0,0.01 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["hand_center_xy"][0].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(j["hand_center_xy"][1].get<double>(), 0.01, 1e-12);
  EXPECT_EQ(j["start_azimuths_deg"], nlohmann::json::array({0.0, 180.0}));
  EXPECT_EQ(j["probes"], 1);
  for (const auto& c : j["contacts"]) {
    EXPECT_NEAR(c["position"][1].get<double>(), 0.01, 1e-3) << c;
  }
  const CliRun turned =
      run("grasp --object box --fingers 3 --orientation 0 --azimuths 0,90,-90 --json");
  ASSERT_EQ(turned.code, 0) << turned.err;
  EXPECT_EQ(nlohmann::json::parse(turned.out)["start_azimuths_deg"],
            nlohmann::json::array({0.0, 90.0, -90.0}));
}

// --wrist-moves (docs/physics.md, "The wrist"): the hand on the arc's ring centre (4.69 cm from
// its centroid, off the material) turned across the arc touches with one finger only; allowed to
// re-centre, it grasps the arc between both fingers and says where the hand went (inside the
// material, 4 to 6.5 cm from the ring centre).
TEST(GraspCli, TheWristReCentresAHandThatTouchedWithOneFinger) {
  const std::string base =
      "grasp --object arc --fingers 2 --orientation 90 --tip-height 0.015 --offset 0,-0.0469 "
      "--open-radius 0.105 --json";
  const CliRun fixed = run(base);
  ASSERT_EQ(fixed.code, 0) << fixed.err;
  const auto a = nlohmann::json::parse(fixed.out);
  EXPECT_EQ(a["wrist_moves"], 0);
  EXPECT_EQ(a["contacts"].size(), 1u);
  EXPECT_TRUE(a["mu0"].is_null());
  const CliRun moved = run(base + " --wrist-moves 2");
  ASSERT_EQ(moved.code, 0) << moved.err;
  const auto b = nlohmann::json::parse(moved.out);
  EXPECT_GE(b["wrist_moves"].get<int>(), 1);
  EXPECT_EQ(b["contacts"].size(), 2u);
  EXPECT_FALSE(b["mu0"].is_null());
  const double hand_r =
      std::hypot(b["final_hand_xy"][0].get<double>(), b["final_hand_xy"][1].get<double>() + 0.0469);
  EXPECT_GT(hand_r, 0.04);
  EXPECT_LT(hand_r, 0.065);
}

// --lift-tests (docs/physics.md, "The lift test"): the hammer grasped across its handle at its
// centroid turns out of the fingers; with lift tests the hand walks to the centre of mass (2.8 cm
// along the handle, from its parts) and holds it, and the JSON says how.
TEST(GraspCli, TheLiftTestMovesTheHandToTheCentreOfMass) {
  const std::string base =
      "grasp --object hammer --fingers 2 --orientation 90 --open-radius 0.12 --json";
  const CliRun fixed = run(base);
  ASSERT_EQ(fixed.code, 0) << fixed.err;
  const auto a = nlohmann::json::parse(fixed.out);
  EXPECT_EQ(a["lift_moves"], 0);
  EXPECT_TRUE(a["lift_offset_xy"].is_null());
  EXPECT_FALSE(a["stable"].get<bool>());
  const CliRun moved = run(base + " --lift-tests 4");
  ASSERT_EQ(moved.code, 0) << moved.err;
  const auto b = nlohmann::json::parse(moved.out);
  EXPECT_GE(b["lift_moves"].get<int>(), 1);
  EXPECT_TRUE(b["stable"].get<bool>());
  ASSERT_EQ(b["lift_offset_xy"].size(), 2u);
  EXPECT_LT(std::hypot(b["lift_offset_xy"][0].get<double>(), b["lift_offset_xy"][1].get<double>()),
            0.001);
  EXPECT_NEAR(b["final_hand_xy"][0].get<double>(), 0.02794, 0.002);
  EXPECT_NEAR(b["final_hand_xy"][1].get<double>(), 0.0, 0.002);
  // The simulator's truth (scoring only): 2.794 cm off when held at the centroid, then under it.
  ASSERT_EQ(a["held_com_offset_xy"].size(), 2u);
  EXPECT_NEAR(std::hypot(a["held_com_offset_xy"][0].get<double>(),
                         a["held_com_offset_xy"][1].get<double>()),
              0.02794, 0.001);
  ASSERT_EQ(b["held_com_offset_xy"].size(), 2u);
  EXPECT_LT(std::hypot(b["held_com_offset_xy"][0].get<double>(),
                       b["held_com_offset_xy"][1].get<double>()),
            0.002);
}

TEST(GraspCli, BadInputExitsTwoWithOneLineNamingTheFlag) {
  { std::ofstream(scratch() / "garbage.obj") << "v 1 2\nf 1 2 3 4 5\n\x01\x02 garbage\n"; }
  write_box_mm_obj();
  const std::string garbage = (scratch() / "garbage.obj").string();
  const std::pair<std::string, std::string> cases[] = {
      {"grasp --object sphere --fingers 2 --orientation 0", "--object"},
      {"grasp --object box --fingers 4 --orientation 0", "--fingers"},
      {"grasp --object box --fingers 1 --orientation 0", "--fingers"},
      {"grasp --object box --fingers 2 --orientation nan", "--orientation"},
      {"grasp --object box --fingers 2 --orientation inf", "--orientation"},
      {"grasp --object box --fingers 2 --orientation 0 --pose 1,2", "--pose"},
      {"grasp --object box --fingers 2 --orientation 0 --pose a,b,c", "--pose"},
      {"grasp --object box --fingers 2 --orientation 0 --pose 0,0,nan", "--pose"},
      {"grasp --object '" + garbage + "' --fingers 2 --orientation 0", "--object"},
      {"grasp --object /no/such/file.stl --fingers 2 --orientation 0", "--object"},
      {"grasp --object box --orientation 0", "--fingers"},
      // The configured set-up must suit the object the user named: the box's footprint reaches
      // 4.72 cm, so an opening of 5 cm starts the 5 mm fingertips inside it; beyond the reach.
      {"grasp --object box --fingers 2 --orientation 0 --open-radius 0.05", "--open-radius"},
      {"grasp --object box --fingers 2 --orientation 0 --open-radius 0.2", "--open-radius"},
      // Fingertips into the table; the fingertips' line contact (from 5 cm up) above the 4 cm box.
      {"grasp --object box --fingers 2 --orientation 0 --tip-height 0.01", "--tip-height"},
      {"grasp --object box --fingers 2 --orientation 0 --tip-height 0.06", "--tip-height"},
      // A 10 cm high box: wide enough open, but its top is above the palm's underside (7.5 cm).
      {"grasp --object '" + (scratch() / "box_mm.obj").string() +
           "' --scale 0.0025 --fingers 2 --orientation 0 --open-radius 0.14",
       "--tip-height"},
      // A start configuration: one azimuth per finger, finite, fingertips apart; an offset of two
      // numbers within reach that leaves the object inside the opening.
      {"grasp --object box --fingers 2 --orientation 0 --azimuths 0,120,240", "--azimuths"},
      {"grasp --object box --fingers 3 --orientation 0 --azimuths 0,180", "--azimuths"},
      {"grasp --object box --fingers 2 --orientation 0 --azimuths 0,nan", "--azimuths"},
      {"grasp --object box --fingers 2 --orientation 0 --azimuths 10,14", "--azimuths"},
      {"grasp --object box --fingers 2 --orientation 0 --azimuths 0,", "--azimuths"},
      {"grasp --object box --fingers 2 --orientation 0 --offset 0.01", "--offset"},
      {"grasp --object box --fingers 2 --orientation 0 --offset 0.01,y", "--offset"},
      {"grasp --object box --fingers 2 --orientation 0 --offset 0.2,0", "--offset"},
      {"grasp --object box --fingers 2 --orientation 0 --offset 0.03,0", "--open-radius"},
      // Re-centrings of the wrist: 0 .. 10.
      {"grasp --object box --fingers 2 --orientation 0 --wrist-moves -1", "--wrist-moves"},
      {"grasp --object box --fingers 2 --orientation 0 --wrist-moves 11", "--wrist-moves"},
      {"grasp --object box --fingers 2 --orientation 0 --wrist-moves x", "--wrist-moves"},
      {"grasp --object box --fingers 2 --orientation 0 --lift-tests -1", "--lift-tests"},
      {"grasp --object box --fingers 2 --orientation 0 --lift-tests 11", "--lift-tests"},
      {"grasp --object box --fingers 2 --orientation 0 --lift-tests x", "--lift-tests"},
  };
  for (const auto& [args, flag] : cases) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(flag), std::string::npos) << args << "\n" << r.err;
  }
}

}  // namespace
