// The log reader (ident/robot_log.h): both header forms, the round trip,
// and every bad input an InputError naming the file and line.
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "ident/robot_log.h"

namespace armtune::ident {
namespace {

const std::vector<std::string> kJoints = {"shoulder", "elbow"};

std::string ErrorOf(const std::string& text) {
  try {
    ParseLogCsv(text, "run.csv", kJoints);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RobotLog, ReadsColumnsByIndexOrByNameInAnyOrder) {
  const RobotLog a = ParseLogCsv("t,q1,q2,tau1,tau2\n0,1,2,3,4\n0.001,5,6,7,8\n", "a.csv", kJoints);
  const RobotLog b = ParseLogCsv("# a comment\ntau_elbow, q_shoulder, t, tau_shoulder, q_elbow\n\n4,1,0,3,2\n8,5,0.001,7,6\n",
                                 "b.csv", kJoints);
  ASSERT_EQ(a.samples(), 2);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.tau, b.tau);
  EXPECT_FALSE(a.has_rates());
  EXPECT_EQ(a.q(1, 1), 6);
  EXPECT_EQ(a.tau(0, 0), 3);
}

TEST(RobotLog, FormatsAndReadsBackBitForBit) {
  RobotLog log;
  log.joints = kJoints;
  log.t = Eigen::VectorXd::LinSpaced(50, 0, 0.049);
  log.q = Eigen::MatrixXd::Random(50, 2);
  log.dq = Eigen::MatrixXd::Random(50, 2) * 1e-7;
  log.tau = Eigen::MatrixXd::Random(50, 2) * 1e3;
  const RobotLog back = ParseLogCsv(FormatLogCsv(log), "x.csv", kJoints);
  EXPECT_EQ(back.t, log.t);
  EXPECT_EQ(back.q, log.q);
  EXPECT_EQ(back.dq, log.dq);
  EXPECT_EQ(back.tau, log.tau);
  EXPECT_FALSE(back.states_run());
  // A log that states the run that made it keeps the statement.
  log.qref = Eigen::MatrixXd::Random(50, 2);
  log.replay_controller = "pid-smc";
  log.replay_gains = R"({"kp": [1, 2], "kd": [3, 4], "ki": [5, 6], "k_sal": 1, "sigma": 0.5})";
  const RobotLog stated = ParseLogCsv(FormatLogCsv(log), "x.csv", kJoints);
  ASSERT_TRUE(stated.states_run());
  EXPECT_EQ(stated.qref, log.qref);
  EXPECT_EQ(stated.q, log.q);
  EXPECT_EQ(stated.replay_controller, "pid-smc");
  EXPECT_EQ(stated.replay_gains, log.replay_gains);
  EXPECT_EQ(stated.replay_gains_line, 2);
}

TEST(RobotLog, ReadsTheRunItStatesByIndexOrByName) {
  const std::string stated = "# replay controller = pid\n# replay gains = {\"kp\": [1, 2]}\n";
  const RobotLog a = ParseLogCsv(stated + "t,q1,q2,tau1,tau2,qref1,qref2\n0,1,2,3,4,5,6\n", "a.csv", kJoints);
  const RobotLog b = ParseLogCsv(stated + "qref_elbow,t,q1,q2,tau1,tau2,qref_shoulder\n6,0,1,2,3,4,5\n", "b.csv", kJoints);
  EXPECT_EQ(a.qref, b.qref);
  EXPECT_EQ(a.qref(0, 1), 6);
  EXPECT_EQ(a.q(0, 0), 1);
  EXPECT_EQ(a.replay_gains, "{\"kp\": [1, 2]}");
  // Other comments, and '# replay' ones without '=', are free text.
  const RobotLog c = ParseLogCsv("# replay of Tuesday's run\n# gains = none\nt,q1,q2,tau1,tau2\n0,1,2,3,4\n", "c.csv",
                                 kJoints);
  EXPECT_FALSE(c.states_run());
}

TEST(RobotLog, APartialOrMalformedStatementNamesTheLine) {
  const std::string h = "t,q1,q2,tau1,tau2,qref1,qref2\n0,1,2,3,4,5,6\n";
  const std::string ctl = "# replay controller = pid\n", gains = "# replay gains = {}\n";
  EXPECT_NE(ErrorOf(ctl + h).find("no '# replay gains' line"), std::string::npos) << ErrorOf(ctl + h);
  EXPECT_NE(ErrorOf(gains + h).find("no '# replay controller' line"), std::string::npos);
  EXPECT_NE(ErrorOf(ctl + gains + "t,q1,q2,tau1,tau2\n0,1,2,3,4\n").find("no qref columns"), std::string::npos);
  EXPECT_NE(ErrorOf("t,q1,q2,tau1,tau2,qref2\n").find("line 1: qref columns for 1 of 2 joints"), std::string::npos);
  EXPECT_EQ(ErrorOf(ctl + "# replay controller = pid\n" + gains + h), "run.csv: line 2: a second '# replay controller' line");
  EXPECT_EQ(ErrorOf("# replay controller = lqr\n" + gains + h),
            "run.csv: line 1: # replay controller = lqr: expected pid or pid-smc");
  EXPECT_NE(ErrorOf(ctl + "# replay gain = {}\n" + h).find("run.csv: line 2: '# replay gain = {}': expected"),
            std::string::npos);
  EXPECT_NE(ErrorOf(ctl + "# replay gains =\n" + h).find("line 2"), std::string::npos);
}

TEST(RobotLog, BadInputNamesTheFileAndTheLine) {
  const std::string h = "t,q1,q2,tau1,tau2\n";
  EXPECT_EQ(ErrorOf(h + "0,1,2,3,4\n0.1,1,2,3\n"), "run.csv: line 3: 4 fields, the header has 5");
  EXPECT_EQ(ErrorOf(h + "0,1,2,3,4\n0.1,1,nan,3,4\n"), "run.csv: line 3, field 3: 'nan' is not a finite number");
  EXPECT_EQ(ErrorOf(h + "0,1,2,3,4\n0.1,1,x,3,4\n"), "run.csv: line 3, field 3: 'x' is not a finite number");
  EXPECT_EQ(ErrorOf(h + "0,1,2,3,4\n0.1,1,,3,4\n"), "run.csv: line 3, field 3: '' is not a finite number");
  EXPECT_EQ(ErrorOf(h + "0,1,2,3,4\n0,1,2,3,4\n"), "run.csv: line 3: t = 0 is not after the previous sample's t = 0");
  EXPECT_EQ(ErrorOf(h + "0.2,1,2,3,4\n0.1,1,2,3,4\n"), "run.csv: line 3: t = 0.1 is not after the previous sample's t = 0.2");
  EXPECT_NE(ErrorOf("t,q1,q2,tau1\n").find("line 1: the header has no tau column for joint 2 ('elbow')"), std::string::npos);
  EXPECT_NE(ErrorOf("t,q1,q2,q3,tau1,tau2\n").find("line 1: unknown column 'q3'"), std::string::npos);
  EXPECT_NE(ErrorOf("t,q1,q2,tau1,tau2,q_wrist\n").find("unknown column 'q_wrist'"), std::string::npos);
  EXPECT_NE(ErrorOf("t,q1,q_shoulder,q2,tau1,tau2\n").find("columns 'q1' and 'q_shoulder' name the same quantity"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,q1,q2,dq1,tau1,tau2\n").find("dq columns for 1 of 2 joints"), std::string::npos);
  EXPECT_NE(ErrorOf("q1,q2,tau1,tau2\n").find("no column 't'"), std::string::npos);
  EXPECT_EQ(ErrorOf(""), "run.csv: no header line (t, q1.., tau1..)");
}

TEST(RobotLog, AMissingFileIsAnInputErrorNamingIt) {
  try {
    ReadLogCsv("/nonexistent/run.csv", kJoints);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/run.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace armtune::ident
