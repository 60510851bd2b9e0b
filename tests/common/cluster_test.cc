// The distribution layer without mpirun, and the byte form results travel in.
//   - Every message type survives the round trip bit for bit, including
//     values a text form would change (NaN payloads, -0, infinities,
//     denormals, unset optionals): the oracle is memcmp of the doubles.
//   - DistributedMap on one process is ParallelFor: results by index, and the
//     error of the lowest index wins whatever the thread count.
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "common/cluster.h"
#include "common/wire.h"
#include "cost/metrics.h"
#include "sim/simulator.h"

namespace armtune {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Metrics Odd() {
  Metrics m;
  m.joints = 3;
  m.ise = -0.0;
  m.ise_per_joint = JVec::Constant(3, std::numeric_limits<double>::denorm_min());
  m.iae = std::numeric_limits<double>::infinity();
  m.itae = std::nan("0x5");
  m.settling_time = 1.25;
  m.settling_time_per_joint[1] = 0.5;
  m.overshoot_pct = 1e-300;
  m.overshoot_pct_per_joint = JVec::LinSpaced(3, -1, 1);
  m.peak_torque = 87.0;
  m.peak_torque_per_joint = JVec::Constant(3, 1.0 / 3.0);
  m.chattering_tv = 2;
  m.control_energy = 3;
  m.max_error = 4;
  m.rms_error = 5;
  m.has_final_value = false;
  return m;
}

TEST(Wire, MetricsRoundTripBitForBit) {
  const Metrics a = Odd();
  const Metrics b = wire::FromBytes<Metrics>(wire::ToBytes(a));
  // The serialized form of the copy is the serialized form of the original:
  // every member travelled (one left out would arrive as its default).
  EXPECT_EQ(wire::ToBytes(a), wire::ToBytes(b));
  EXPECT_EQ(b.joints, 3);
  EXPECT_TRUE(SameBits(b.ise, -0.0));
  EXPECT_TRUE(SameBits(b.itae, a.itae));
  EXPECT_TRUE(std::isinf(b.iae));
  ASSERT_EQ(b.ise_per_joint.size(), 3);
  EXPECT_TRUE(SameBits(b.ise_per_joint[2], std::numeric_limits<double>::denorm_min()));
  EXPECT_EQ(b.settling_time, 1.25);
  EXPECT_FALSE(b.settling_time_per_joint[0].has_value());
  EXPECT_EQ(b.settling_time_per_joint[1], 0.5);
  EXPECT_EQ(b.overshoot_pct_per_joint, a.overshoot_pct_per_joint);
  EXPECT_FALSE(b.has_final_value);
}

TEST(Wire, SimResultAndContainers) {
  SimResult r;
  r.status = {SimStatusCode::kBudgetExceeded, 3.5, "rhs budget exceeded"};
  r.metrics = Odd();
  r.rhs_evals = 123456789012L;
  r.steps = 7;
  r.rejected = 2;
  std::vector<std::optional<SimResult>> v{r, std::nullopt, SimResult{}};
  const auto w = wire::FromBytes<std::vector<std::optional<SimResult>>>(wire::ToBytes(v));
  ASSERT_EQ(w.size(), 3u);
  ASSERT_TRUE(w[0].has_value());
  EXPECT_FALSE(w[1].has_value());
  EXPECT_EQ(w[0]->status.code, SimStatusCode::kBudgetExceeded);
  EXPECT_EQ(w[0]->status.reason, "rhs budget exceeded");
  EXPECT_EQ(w[0]->rhs_evals, 123456789012L);
  EXPECT_EQ(wire::ToBytes(v), wire::ToBytes(w));
  // Empty containers (an empty vector's data() may be null).
  const std::vector<double> none;
  EXPECT_TRUE(wire::FromBytes<std::vector<double>>(wire::ToBytes(none)).empty());
  EXPECT_TRUE(wire::FromBytes<std::string>(wire::ToBytes(std::string())).empty());
}

TEST(Wire, JsonAndMapsAndTruncatedMessages) {
  const nlohmann::json j = {{"cr", 0.95}, {"third", 1.0 / 3.0}, {"name", "LN_COBYLA"}};
  const auto k = wire::FromBytes<nlohmann::json>(wire::ToBytes(j));
  EXPECT_EQ(k, j);
  EXPECT_TRUE(SameBits(k["third"].get<double>(), 1.0 / 3.0));
  const std::map<std::string, int> m{{"a", 1}, {"b", 2}};
  EXPECT_EQ((wire::FromBytes<std::map<std::string, int>>(wire::ToBytes(m))), m);
  std::string cut = wire::ToBytes(Odd());
  cut.pop_back();
  EXPECT_THROW(wire::FromBytes<Metrics>(cut), std::logic_error);
  EXPECT_THROW(wire::FromBytes<Metrics>(wire::ToBytes(Odd()) + "x"), std::logic_error);
}

TEST(Cluster, OneProcessIsRankZeroOfOne) {
  EXPECT_EQ(cluster::Size(), 1);
  EXPECT_TRUE(cluster::Root());
  EXPECT_FALSE(cluster::Distributed());
  EXPECT_EQ(cluster::detail::OnRoot([] { return std::string("text"); }), "text");
  EXPECT_THROW(cluster::detail::OnRoot([]() -> bool { throw InputError("bad"); }), InputError);
  EXPECT_EQ(cluster::BroadcastBytes("abc"), "abc");
  const std::string abc = "abc";
  EXPECT_EQ(cluster::AllGatherBytes(abc), std::vector<std::string_view>{"abc"});
}

TEST(Cluster, DistributedMapIsByIndexAndTheLowestErrorWins) {
  for (int threads : {1, 2, 4}) {
    const auto v = cluster::DistributedMap<long>(101, threads, [](long i) { return i * i; });
    ASSERT_EQ(v.size(), 101u);
    for (long i = 0; i < 101; ++i) EXPECT_EQ(v[static_cast<size_t>(i)], i * i);
    try {
      (void)cluster::DistributedMap<int>(50, threads, [](long i) -> int {
        if (i % 7 == 3) throw InputError("item " + std::to_string(i));
        return 0;
      });
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_STREQ(e.what(), "item 3") << threads << " threads";
    }
  }
}

TEST(Cluster, ErrorsKeepTheirKindAcrossRanks) {
  // What another rank's error becomes here: its kind decides the exit status.
  auto through = [](std::exception_ptr e) { cluster::detail::Raise(cluster::detail::Capture(e)); };
  EXPECT_THROW(through(std::make_exception_ptr(InputError("x"))), InputError);
  EXPECT_THROW(through(std::make_exception_ptr(OutputError("x"))), OutputError);
  EXPECT_THROW(through(std::make_exception_ptr(std::logic_error("x"))), std::runtime_error);
}

}  // namespace
}  // namespace armtune
