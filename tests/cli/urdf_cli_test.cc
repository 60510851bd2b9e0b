// URDF arms (SPEC section 10) through the command line, as a user runs them:
// every command on the three-link arm (N = 3), and bad input that exits 2
// naming the file and the element.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cli.h"

namespace {

namespace fs = std::filesystem;
using armtune::testing::RunArmtune;
using armtune::testing::Slurp;

const std::string kArms = std::string(ARMTUNE_SOURCE_DIR) + "/problems/arms/";

class UrdfCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("armtune_urdf_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // problems/planar3.toml with the URDF at its absolute path and `extra` appended.
  std::string Planar3(const std::string& name, const std::string& extra = "", const std::string& urdf = "") {
    std::string text = Slurp(std::string(ARMTUNE_SOURCE_DIR) + "/problems/planar3.toml");
    const std::string rel = "\"arms/planar-3link.urdf\"";
    text.replace(text.find(rel), rel.size(), "\"" + (urdf.empty() ? kArms + "planar-3link.urdf" : urdf) + "\"");
    std::ofstream(dir_ / name) << text << extra;
    return (dir_ / name).string();
  }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  fs::path dir_;
};

TEST_F(UrdfCli, EveryCommandRunsOnTheThreeLinkArm) {
  const std::string problem =
      Planar3("p3.toml", "\n[compare]\ndraws = 4\n\n[tuning.robust]\ndraws = 2\nvalidate_draws = 4\n");
  const auto sim = RunArmtune("simulate --problem " + problem + " --json --out s", dir_);
  ASSERT_EQ(sim.status, 0) << sim.err;
  const auto sj = nlohmann::json::parse(sim.out);
  EXPECT_EQ(sj["joints"], 3);
  EXPECT_EQ(sj["model"], "urdf");
  EXPECT_EQ(sj["metrics"]["ise_per_joint"].size(), 3u);
  EXPECT_EQ(sj["metrics"]["settling_time_per_joint"].size(), 3u);
  const std::string csv = Slurp(dir_ / "s" / "trajectory-pid-smc.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,x1,x2,x3,q1,q2,q3,dq1,dq2,dq3,tau1,tau2,tau3,e1,e2,e3,qd1,qd2,qd3");

  const auto tune = RunArmtune("tune --problem " + problem + " --controller pid --max-evals 40 --threads 2 --out t --json", dir_);
  ASSERT_EQ(tune.status, 0) << tune.err;
  const auto tj = nlohmann::json::parse(tune.out);
  EXPECT_EQ(tj["gains"]["tuned"]["kp"].size(), 3u);
  EXPECT_TRUE(tj["feasible"].get<bool>());
  // (40 evaluations may find nothing better: then the start, the reference
  // gains through log10 and back, equal to rounding.)
  EXPECT_LE(tj["metrics"]["tuned"]["ise"].get<double>(), tj["metrics"]["paper"]["ise"].get<double>() * (1 + 1e-9));
  EXPECT_TRUE(tj["problem"].contains("robot_urdf"));
  // verify re-simulates from the report alone: the URDF is embedded.
  const auto ver = RunArmtune("verify t/report.json", dir_);
  EXPECT_EQ(ver.status, 0) << ver.out << ver.err;

  // Robust tuning draws perturbed chains (mass and inertia per body, a tip payload); verify re-checks it.
  const auto rob = RunArmtune("tune --problem " + problem + " --controller pid --robust --max-evals 10 --out r", dir_);
  ASSERT_EQ(rob.status, 0) << rob.err;
  const auto rver = RunArmtune("verify r/report.json", dir_);
  EXPECT_EQ(rver.status, 0) << rver.out << rver.err;

  const auto cmp = RunArmtune("compare --problem " + problem + " --tuned t/report.json --scenarios nominal,mismatch,torque-limit --out c --json", dir_);
  ASSERT_EQ(cmp.status, 0) << cmp.err;
  const std::string md = Slurp(dir_ / "c" / "compare.md");
  EXPECT_NE(md.find("each moving body's mass and inertia"), std::string::npos) << md;
  // The default list drops the paper-printed scenario (the built-in arm's misprint); asking for it is an error.
  const auto printed = RunArmtune("compare --problem " + problem + " --scenarios paper-printed --out c2", dir_);
  EXPECT_EQ(printed.status, 2);
  EXPECT_NE(printed.err.find("paper-printed"), std::string::npos) << printed.err;

  const auto par = RunArmtune("pareto --problem " + problem + " --controller pid --pop 8 --gens 2 --no-check --out p", dir_);
  ASSERT_EQ(par.status, 0) << par.err;
  EXPECT_TRUE(fs::exists(dir_ / "p" / "front.csv"));
}

// A robust report on a URDF arm states what its draws apply: the payload
// bound of that arm (0.2 x the mass its last joint moves) and no length
// tolerance (a URDF arm's geometry is taken as exact), in report.json, in
// README.md and in compare's mismatch scenario, which draws the same plants.
TEST_F(UrdfCli, ARobustReportOnThePumaStatesThePayloadBoundItDrew) {
  std::string text = Slurp(std::string(ARMTUNE_SOURCE_DIR) + "/problems/puma560.toml");
  const std::string rel = "\"arms/puma560.urdf\"";
  text.replace(text.find(rel), rel.size(), "\"" + kArms + "puma560.urdf\"");
  Write("puma.toml", text + "\n[tuning.robust]\ndraws = 2\nvalidate_draws = 3\n\n[compare]\ndraws = 3\n");
  const auto rob = RunArmtune("tune --problem puma.toml --controller pid --robust --max-evals 4 --threads 2 --out r", dir_);
  ASSERT_EQ(rob.status, 0) << rob.err;
  const auto j = nlohmann::json::parse(Slurp(dir_ / "r" / "report.json"));
  const auto& u = j["robust"]["settings"]["uncertainty"];
  const double link6_kg = 0.09;  // <mass value="0.09"/> of link6 in problems/arms/puma560.urdf; the tool link is massless
  EXPECT_DOUBLE_EQ(u["payload_max"].get<double>(), 0.2 * link6_kg);
  EXPECT_EQ(u["length_tolerance"].get<double>(), 0.0);
  const std::string md = Slurp(dir_ / "r" / "report.md");
  EXPECT_NE(md.find("payload up to 0.018 kg at the tip; geometry exact"), std::string::npos) << md;
  EXPECT_EQ(md.find("masses and lengths"), std::string::npos) << md;
  const auto ver = RunArmtune("verify r/report.json", dir_);
  EXPECT_EQ(ver.status, 0) << ver.out << ver.err;

  const auto cmp = RunArmtune("compare --problem puma.toml --scenarios mismatch --threads 2 --out c --json", dir_);
  ASSERT_EQ(cmp.status, 0) << cmp.err;
  const auto cj = nlohmann::json::parse(cmp.out);
  const auto& settings = cj["scenarios"][0]["settings"];
  EXPECT_DOUBLE_EQ(settings["payload_max"].get<double>(), 0.2 * link6_kg) << settings;
  EXPECT_EQ(settings["length_tolerance"].get<double>(), 0.0) << settings;
}

// Every kind of bad input exits 2 with a message naming the file and the element.
TEST_F(UrdfCli, BadInputExitsTwoNamingTheFileAndTheElement) {
  const std::string good = Slurp(kArms + "planar-3link.urdf");
  auto expect_error = [&](const std::string& problem, const std::string& want) {
    const auto r = RunArmtune("simulate --problem " + problem + " --out o", dir_);
    EXPECT_EQ(r.status, 2) << want << "\n" << r.err;
    EXPECT_NE(r.err.find(want), std::string::npos) << "want: " << want << "\ngot: " << r.err;
  };
  expect_error(Planar3("missing.toml", "", (dir_ / "nope.urdf").string()), "no such file");
  Write("broken.urdf", good.substr(0, good.size() / 2));
  expect_error(Planar3("broken.toml", "", (dir_ / "broken.urdf").string()), "broken.urdf: not a valid URDF robot");
  {
    std::string t = Slurp(Planar3("tmp.toml"));
    t.replace(t.find("base = \"base\""), 13, "base = \"plinth\"");
    Write("base.toml", t);
    expect_error((dir_ / "base.toml").string(), "[robot] base = 'plinth': no link of that name");
  }
  {
    std::string t = Slurp(Planar3("tmp.toml"));
    t.replace(t.find("tip = \"tool\""), 12, "tip = \"gripper\"");
    Write("tip.toml", t);
    expect_error((dir_ / "tip.toml").string(), "[robot] tip = 'gripper': no link of that name");
    std::string u = Slurp(Planar3("tmp.toml"));
    u.replace(u.find("base = \"base\""), 13, "base = \"link2\"");
    u.replace(u.find("tip = \"tool\""), 12, "tip = \"link1\"");
    Write("chain.toml", u);
    expect_error((dir_ / "chain.toml").string(), "no chain from base 'link2' to tip 'link1'");
  }
  {
    std::string u = good;
    const std::string j2 = "<joint name=\"joint2\" type=\"revolute\">";
    u.replace(u.find(j2), j2.size(), "<joint name=\"joint2\" type=\"prismatic\">");
    Write("prismatic.urdf", u);
    expect_error(Planar3("prismatic.toml", "", (dir_ / "prismatic.urdf").string()), "joint 'joint2' is prismatic");
    std::string f = good;
    f.replace(f.find(j2), j2.size(), "<joint name=\"joint2\" type=\"floating\">");
    Write("floating.urdf", f);
    expect_error(Planar3("floating.toml", "", (dir_ / "floating.urdf").string()), "joint 'joint2' is floating");
  }
  {
    std::string u = good;
    const size_t a = u.find("<inertial>", u.find("<link name=\"link3\">"));
    const size_t b = u.find("</inertial>", a) + std::string("</inertial>").size();
    u.erase(a, b - a);
    Write("massless.urdf", u);
    expect_error(Planar3("massless.toml", "", (dir_ / "massless.urdf").string()),
                 "link 'link3' (moved by joint 'joint3') has no <inertial> element");
  }
  {
    std::string t = Slurp(Planar3("tmp.toml"));
    t.replace(t.find("q0 = [\"pi/2\", \"-pi/4\", \"pi/4\"]"), 31, "q0 = [\"pi/2\", \"-pi/4\"]");
    Write("q0.toml", t);
    expect_error((dir_ / "q0.toml").string(), "[task] q0 has 2 entries; the arm has N = 3 joints, so it needs 3");
    std::string g = Slurp(Planar3("tmp.toml"));
    g.replace(g.find("kd = [12, 12, 12]"), 17, "kd = [12, 12]");
    Write("gains.toml", g);
    expect_error((dir_ / "gains.toml").string(), "[gains.pid] kd has 2 entries; the arm has N = 3 joints");
    std::string m = Slurp(Planar3("tmp.toml"));
    m.replace(m.find("g = 9.81"), 8, "g = 9.81\nm = [1, 1]");
    Write("mass.toml", m);
    expect_error((dir_ / "mass.toml").string(), "[robot] m: is not read with urdf");
  }
  // A gains file for the wrong N.
  Write("two.json", R"({"kp": [30, 32], "kd": [12, 22], "ki": [20, 30]})");
  const auto r = RunArmtune("simulate --problem " + Planar3("ok.toml") + " --controller pid --gains two.json --out o", dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--gains two.json: kp has 2 entries; the arm has N = 3 joints"), std::string::npos) << r.err;
}

}  // namespace
