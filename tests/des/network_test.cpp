#include "des/network.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/error.h"

namespace tstsim::des {
namespace {

Message msg(std::string category, std::size_t bytes) {
  return Message{std::move(category), std::vector<std::uint8_t>(bytes, 0xab)};
}

TEST(Network, EndpointIdsFollowCreationOrder) {
  Simulator sim;
  Network net(sim, RandomStream(1));
  EXPECT_EQ(net.add_endpoint("operator"), 0);
  EXPECT_EQ(net.add_endpoint("P1"), 1);
  EXPECT_EQ(net.add_endpoint("P2"), 2);
  EXPECT_EQ(net.endpoint_count(), 3u);
  EXPECT_EQ(net.endpoint("P1"), 1);
  EXPECT_EQ(net.endpoint_name(2), "P2");
  EXPECT_EQ(net.find_endpoint("P3"), std::nullopt);
  EXPECT_THROW((void)net.endpoint("P3"), InputError);
  EXPECT_THROW(net.add_endpoint("P1"), InputError);
  EXPECT_THROW(net.add_endpoint(""), InputError);
}

TEST(Network, DeliveryTimeIsLatencyPlusSizeOverBandwidthExactly) {
  Simulator sim;
  LinkModel link;
  link.base_latency = Time::ms(2);
  link.bandwidth_bytes_per_s = 1e6;  // 1 MB/s: 1 byte per microsecond
  Network net(sim, RandomStream(1), link);
  std::vector<Delivery> got;
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b = net.add_endpoint("B", [&](const Delivery& d) { got.push_back(d); });
  sim.schedule_at(Time::ms(10), [&] { net.send(a, b, msg("auction", 1250)); });
  sim.run();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].from, a);
  EXPECT_EQ(got[0].to, b);
  EXPECT_EQ(got[0].sent, Time::ms(10));
  EXPECT_EQ(got[0].received, Time::ms(10) + Time::ms(2) + Time::us(1250));
  EXPECT_EQ(got[0].message.category, "auction");
  EXPECT_EQ(got[0].message.payload, std::vector<std::uint8_t>(1250, 0xab));
  // Partial nanoseconds round up: 1 byte at 3 B/s takes 333333333.3.. ns.
  LinkModel slow;
  slow.bandwidth_bytes_per_s = 3.0;
  EXPECT_EQ(Network::transmission_delay(slow, 1), Time::ns(333'333'334));
  EXPECT_EQ(Network::transmission_delay(slow, 3), Time::s(1));
  EXPECT_EQ(Network::transmission_delay(slow, 0), Time::zero());
  LinkModel ideal;
  ideal.base_latency = Time::us(7);
  EXPECT_EQ(Network::transmission_delay(ideal, 1'000'000), Time::us(7));
  LinkModel absurd;
  absurd.bandwidth_bytes_per_s = 1e-12;
  EXPECT_THROW((void)Network::transmission_delay(absurd, 1000), std::overflow_error);
}

TEST(Network, JitterStaysWithinItsBound) {
  Simulator sim;
  LinkModel link;
  link.base_latency = Time::ms(1);
  link.jitter = Time::us(200);
  link.fifo = false;  // measure raw delays
  Network net(sim, RandomStream(3), link);
  std::vector<Time> delays;
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b =
      net.add_endpoint("B", [&](const Delivery& d) { delays.push_back(d.received - d.sent); });
  for (int i = 0; i < 2000; ++i) net.send(a, b, msg("c", 0));
  sim.run();
  ASSERT_EQ(delays.size(), 2000u);
  const auto [lo, hi] = std::minmax_element(delays.begin(), delays.end());
  EXPECT_GE(*lo, Time::ms(1));
  EXPECT_LE(*hi, Time::ms(1) + Time::us(200));
  EXPECT_LT(*lo, Time::ms(1) + Time::us(10));  // the range is actually used
  EXPECT_GT(*hi, Time::ms(1) + Time::us(190));
}

TEST(Network, PerLinkOverrides) {
  Simulator sim;
  LinkModel slow;
  slow.base_latency = Time::ms(50);
  LinkModel fast;
  fast.base_latency = Time::ms(1);
  Network net(sim, RandomStream(1), slow);
  std::vector<std::pair<std::string, Time>> got;
  ReceiveFn record = [&](const Delivery& d) {
    got.emplace_back(net.endpoint_name(d.from) + ">" + net.endpoint_name(d.to), d.received);
  };
  const EndpointId a = net.add_endpoint("A", record);
  const EndpointId b = net.add_endpoint("B", record);
  const EndpointId c = net.add_endpoint("C", record);
  net.set_link(a, b, fast);                             // both directions
  net.set_link(a, c, fast, /*both_directions=*/false);  // A->C only
  EXPECT_EQ(net.link(b, a).base_latency, Time::ms(1));
  EXPECT_EQ(net.link(c, a).base_latency, Time::ms(50));
  net.send(a, b, msg("x", 0));
  net.send(b, a, msg("x", 0));
  net.send(a, c, msg("x", 0));
  net.send(c, a, msg("x", 0));
  net.send(b, c, msg("x", 0));
  sim.run();
  const std::vector<std::pair<std::string, Time>> expected = {{"A>B", Time::ms(1)},
                                                              {"B>A", Time::ms(1)},
                                                              {"A>C", Time::ms(1)},
                                                              {"C>A", Time::ms(50)},
                                                              {"B>C", Time::ms(50)}};
  EXPECT_EQ(got, expected);
}

TEST(Network, InvalidLinkModelsAreInputErrors) {
  Simulator sim;
  Network net(sim, RandomStream(1));
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b = net.add_endpoint("B");
  LinkModel m;
  m.loss = 1.5;
  EXPECT_THROW(net.set_link(a, b, m), InputError);
  m = LinkModel{};
  m.bandwidth_bytes_per_s = 0.0;
  EXPECT_THROW(net.set_default_link(m), InputError);
  m = LinkModel{};
  m.jitter = Time::ns(-1);
  EXPECT_THROW(net.set_link(a, b, m), InputError);
  m = LinkModel{};
  m.duplication = std::nan("");
  EXPECT_THROW(net.set_link(a, b, m), InputError);
  EXPECT_THROW(net.set_endpoint_down(a, Time::ms(2), Time::ms(1)), InputError);
}

// Sends n numbered messages a -> b with the given link; returns the order they arrived in.
std::vector<int> arrival_order(const LinkModel& link, int n, std::uint64_t seed) {
  Simulator sim;
  Network net(sim, RandomStream(seed), link);
  std::vector<int> order;
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b = net.add_endpoint(
      "B", [&](const Delivery& d) { order.push_back(static_cast<int>(d.message.payload.size())); });
  for (int i = 0; i < n; ++i) {
    sim.schedule_at(Time::us(10 * i), [&net, a, b, i] { net.send(a, b, msg("seq", i)); });
  }
  sim.run();
  return order;
}

int inversions(const std::vector<int>& v) {
  int n = 0;
  for (std::size_t i = 1; i < v.size(); ++i) n += v[i] < v[i - 1] ? 1 : 0;
  return n;
}

TEST(Network, FifoLinksKeepSendOrderDespiteJitter) {
  LinkModel link;
  link.base_latency = Time::ms(1);
  link.jitter = Time::ms(1);  // far more than the 10 us send spacing
  const std::vector<int> fifo = arrival_order(link, 500, 5);
  ASSERT_EQ(fifo.size(), 500u);
  EXPECT_EQ(inversions(fifo), 0);
  link.fifo = false;
  EXPECT_GT(inversions(arrival_order(link, 500, 5)), 50);
}

TEST(Network, ReorderProbabilityLetsSomeMessagesOvertake) {
  LinkModel link;
  link.base_latency = Time::ms(1);
  link.reorder = 0.2;
  link.reorder_delay = Time::ms(1);
  const std::vector<int> order = arrival_order(link, 1000, 6);
  ASSERT_EQ(order.size(), 1000u);
  const int inv = inversions(order);
  EXPECT_GT(inv, 50);
  EXPECT_LT(inv, 400);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(sorted[static_cast<std::size_t>(i)], i);
}

TEST(Network, LossRateAndCountersAgree) {
  Simulator sim;
  LinkModel link;
  link.loss = 0.1;
  Network net(sim, RandomStream::derive(17, "network"), link);
  int received = 0;
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b = net.add_endpoint("B", [&](const Delivery&) { ++received; });
  int drops_traced = 0;
  net.set_trace([&](const TraceEvent& e) {
    if (e.kind == TraceEvent::Kind::kDrop) {
      ++drops_traced;
      EXPECT_EQ(e.reason, DropReason::kLoss);
    }
  });
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) net.send(a, b, msg("auction", 10));
  sim.run();
  const CategoryCounters c = net.counters("auction");
  EXPECT_EQ(c.sent_messages, static_cast<std::uint64_t>(kN));
  EXPECT_EQ(c.sent_bytes, 10u * kN);
  EXPECT_EQ(c.delivered_messages + c.dropped_messages, c.sent_messages);
  EXPECT_EQ(c.delivered_messages, static_cast<std::uint64_t>(received));
  EXPECT_EQ(c.dropped_messages, static_cast<std::uint64_t>(drops_traced));
  EXPECT_EQ(c.dropped_bytes, 10u * c.dropped_messages);
  // Binomial(20000, 0.1): sd = 42; allow about 5 sd.
  EXPECT_NEAR(static_cast<double>(c.dropped_messages) / kN, 0.1, 0.0105);
}

TEST(Network, DuplicationRateAndCounters) {
  Simulator sim;
  LinkModel link;
  link.duplication = 0.25;
  link.base_latency = Time::ms(1);
  link.jitter = Time::us(100);
  Network net(sim, RandomStream(18), link);
  std::vector<int> copies(10000, 0);
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b = net.add_endpoint("B");
  std::vector<std::uint64_t> ids;
  net.set_trace([&](const TraceEvent& e) {
    if (e.kind == TraceEvent::Kind::kDeliver) ++copies[e.message_id - 1];
  });
  for (int i = 0; i < 10000; ++i) ids.push_back(net.send(a, b, msg("delegation", 4)));
  EXPECT_EQ(ids.front(), 1u);
  EXPECT_EQ(ids.back(), 10000u);
  sim.run();
  const CategoryCounters c = net.counters("delegation");
  EXPECT_EQ(c.sent_messages, 10000u);
  EXPECT_EQ(c.delivered_messages, c.sent_messages + c.duplicated_messages);
  EXPECT_EQ(c.delivered_bytes, 4u * c.delivered_messages);
  EXPECT_EQ(c.dropped_messages, 0u);
  EXPECT_NEAR(static_cast<double>(c.duplicated_messages) / 10000.0, 0.25, 0.022);
  for (const int k : copies) ASSERT_TRUE(k == 1 || k == 2);
  EXPECT_EQ(static_cast<std::uint64_t>(std::count(copies.begin(), copies.end(), 2)),
            c.duplicated_messages);
}

TEST(Network, LinkPartitionDropsMessagesSentWhileDown) {
  Simulator sim;
  LinkModel link;
  link.base_latency = Time::ms(3);
  Network net(sim, RandomStream(1), link);
  std::vector<std::string> trace;
  std::vector<Time> sent_times_received;
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b =
      net.add_endpoint("B", [&](const Delivery& d) { sent_times_received.push_back(d.sent); });
  const EndpointId c = net.add_endpoint("C");
  net.set_trace([&](const TraceEvent& e) { trace.push_back(net.format_trace_line(e)); });
  net.set_link_down(a, b, Time::ms(10), Time::ms(20));
  EXPECT_TRUE(net.link_up(a, b, Time::ms(9)));
  EXPECT_FALSE(net.link_up(a, b, Time::ms(10)));
  EXPECT_FALSE(net.link_up(b, a, Time::ms(19)));
  EXPECT_TRUE(net.link_up(a, b, Time::ms(20)));  // half-open interval
  EXPECT_TRUE(net.link_up(a, c, Time::ms(15)));
  for (const int ms : {5, 9, 10, 15, 19, 20, 25}) {
    sim.schedule_at(Time::ms(ms), [&] { net.send(a, b, msg("constraint", 8)); });
  }
  sim.schedule_at(Time::ms(15), [&] { net.send(b, a, msg("constraint", 8)); });
  sim.run();
  // The message sent at 9 ms is in flight during the outage and still arrives.
  EXPECT_EQ(sent_times_received,
            (std::vector<Time>{Time::ms(5), Time::ms(9), Time::ms(20), Time::ms(25)}));
  const CategoryCounters k = net.counters("constraint");
  EXPECT_EQ(k.sent_messages, 8u);
  EXPECT_EQ(k.dropped_messages, 4u);
  EXPECT_EQ(k.delivered_messages, 4u);
  EXPECT_NE(std::find(trace.begin(), trace.end(),
                      "0.015000000s drop B->A constraint 8B id=5 reason=link_down"),
            trace.end());
  EXPECT_NE(std::find(trace.begin(), trace.end(),
                      "0.010000000s drop A->B constraint 8B id=3 reason=link_down"),
            trace.end());
}

TEST(Network, OneWayLinkOutage) {
  Simulator sim;
  Network net(sim, RandomStream(1));
  int at_a = 0;
  int at_b = 0;
  const EndpointId a = net.add_endpoint("A", [&](const Delivery&) { ++at_a; });
  const EndpointId b = net.add_endpoint("B", [&](const Delivery&) { ++at_b; });
  net.set_link_down(a, b, Time::zero(), Time::max(), /*both_directions=*/false);
  net.send(a, b, msg("x", 1));
  net.send(b, a, msg("x", 1));
  sim.run();
  EXPECT_EQ(at_a, 1);
  EXPECT_EQ(at_b, 0);
}

TEST(Network, EndpointOutageBlocksSendingAndReceiving) {
  Simulator sim;
  LinkModel link;
  link.base_latency = Time::ms(4);
  Network net(sim, RandomStream(1), link);
  std::vector<DropReason> reasons;
  int delivered = 0;
  ReceiveFn count = [&](const Delivery&) { ++delivered; };
  const EndpointId a = net.add_endpoint("A", count);
  const EndpointId b = net.add_endpoint("B", count);
  net.set_trace([&](const TraceEvent& e) {
    if (e.kind == TraceEvent::Kind::kDrop) reasons.push_back(e.reason);
  });
  net.set_endpoint_down(b, Time::ms(10), Time::ms(20));
  EXPECT_FALSE(net.endpoint_up(b, Time::ms(10)));
  EXPECT_TRUE(net.endpoint_up(b, Time::ms(20)));
  sim.schedule_at(Time::ms(8), [&] { net.send(a, b, msg("x", 1)); });   // arrives at 12: down
  sim.schedule_at(Time::ms(12), [&] { net.send(b, a, msg("x", 1)); });  // sender down
  sim.schedule_at(Time::ms(13), [&] { net.send(a, b, msg("x", 1)); });  // receiver down
  sim.schedule_at(Time::ms(19), [&] { net.send(a, b, msg("x", 1)); });  // receiver down
  sim.schedule_at(Time::ms(20), [&] { net.send(a, b, msg("x", 1)); });  // up again: delivered
  sim.run();
  EXPECT_EQ(delivered, 1);
  EXPECT_EQ(reasons,
            (std::vector<DropReason>{DropReason::kSenderDown, DropReason::kReceiverDown,
                                     DropReason::kReceiverDown, DropReason::kReceiverDown}));
  EXPECT_EQ(net.counters("x").dropped_messages, 4u);
}

TEST(Network, BroadcastReachesEveryOtherEndpoint) {
  Simulator sim;
  Network net(sim, RandomStream(1));
  std::vector<EndpointId> receivers;
  ReceiveFn record = [&](const Delivery& d) {
    EXPECT_EQ(d.from, 1);
    receivers.push_back(d.to);
  };
  for (const char* n : {"op", "P1", "P2", "P3"}) net.add_endpoint(n, record);
  EXPECT_EQ(net.broadcast(1, msg("auction", 100)), 3u);
  sim.run();
  EXPECT_EQ(receivers, (std::vector<EndpointId>{0, 2, 3}));
  EXPECT_EQ(net.counters("auction").sent_messages, 3u);
  EXPECT_EQ(net.counters("auction").sent_bytes, 300u);
}

TEST(Network, CountersPerCategoryAndTotals) {
  Simulator sim;
  Network net(sim, RandomStream(1));
  const EndpointId a = net.add_endpoint("A");
  const EndpointId b = net.add_endpoint("B");
  net.send(a, b, msg("auction", 10));
  net.send(a, b, msg("auction", 20));
  net.send(b, a, msg("delegation", 5));
  net.send(b, a, msg("constraint", 1));
  sim.run();
  ASSERT_EQ(net.counters().size(), 3u);
  EXPECT_EQ(net.counters().begin()->first, "auction");  // category order
  EXPECT_EQ(net.counters("auction").sent_messages, 2u);
  EXPECT_EQ(net.counters("auction").sent_bytes, 30u);
  EXPECT_EQ(net.counters("auction").delivered_bytes, 30u);
  EXPECT_EQ(net.counters("delegation").delivered_messages, 1u);
  EXPECT_EQ(net.counters("unknown"), CategoryCounters{});
  const CategoryCounters t = net.totals();
  EXPECT_EQ(t.sent_messages, 4u);
  EXPECT_EQ(t.sent_bytes, 36u);
  EXPECT_EQ(t.delivered_messages, 4u);
}

TEST(Network, ReceiversMayReplyAndTheTraceLinesAreExact) {
  Simulator sim;
  LinkModel link;
  link.base_latency = Time::ms(2);
  link.bandwidth_bytes_per_s = 1e6;
  Network net(sim, RandomStream(1), link);
  std::vector<std::string> lines;
  net.set_trace([&](const TraceEvent& e) { lines.push_back(net.format_trace_line(e)); });
  const EndpointId a = net.add_endpoint("A");
  net.add_endpoint("B", [&](const Delivery& d) { net.send(d.to, d.from, msg("reply", 50)); });
  net.send(a, 1, msg("auction", 1250));
  sim.run();
  const std::vector<std::string> expected = {
      "0.000000000s send A->B auction 1250B id=1",
      "0.003250000s deliver A->B auction 1250B id=1",
      "0.003250000s send B->A reply 50B id=2",
      "0.005300000s deliver B->A reply 50B id=2",
  };
  EXPECT_EQ(lines, expected);
}

// A busy run with every random feature on; returns its trace.
std::vector<std::string> traced_run(std::uint64_t seed) {
  Simulator sim;
  LinkModel link;
  link.base_latency = Time::ms(5);
  link.bandwidth_bytes_per_s = 250'000;
  link.jitter = Time::ms(2);
  link.loss = 0.05;
  link.duplication = 0.05;
  link.reorder = 0.1;
  Network net(sim, RandomStream::derive(seed, "network"), link);
  RandomStream agent = RandomStream::derive(seed, "agents");
  std::vector<std::string> lines;
  net.set_trace([&](const TraceEvent& e) { lines.push_back(net.format_trace_line(e)); });
  constexpr int kN = 6;
  const char* categories[] = {"auction", "delegation", "constraint"};
  for (int i = 0; i < kN; ++i) {
    net.add_endpoint("P" + std::to_string(i), [&](const Delivery& d) {
      if (d.received > Time::s(2)) return;
      const auto to = static_cast<EndpointId>(agent.uniform_int(0, kN - 1));
      const auto cat = static_cast<std::size_t>(agent.uniform_int(0, 2));
      net.send(d.to, to, msg(categories[cat], static_cast<std::size_t>(agent.uniform_int(1, 900))));
    });
  }
  net.set_link_down(0, 1, Time::ms(300), Time::ms(600));
  net.set_endpoint_down(2, Time::ms(800), Time::ms(900));
  for (int i = 0; i < kN; ++i) net.broadcast(i, msg("auction", 64));
  sim.run();
  return lines;
}

TEST(Network, SameSeedGivesAByteIdenticalTrace) {
  const std::vector<std::string> first = traced_run(2026);
  const std::vector<std::string> second = traced_run(2026);
  ASSERT_GT(first.size(), 1000u);
  EXPECT_EQ(first, second);
  const auto has = [&](const std::string& word) {
    return std::any_of(first.begin(), first.end(),
                       [&](const std::string& l) { return l.find(word) != std::string::npos; });
  };
  EXPECT_TRUE(has("reason=loss"));
  EXPECT_TRUE(has("reason=link_down"));
  EXPECT_TRUE(has("reason=receiver_down"));
  EXPECT_TRUE(has(" dup"));
  EXPECT_NE(traced_run(2027), first);
}

TEST(Network, DestroyingTheNetworkCancelsItsDeliveries) {
  Simulator sim;
  {
    LinkModel link;
    link.base_latency = Time::ms(1);
    Network net(sim, RandomStream(1), link);
    const EndpointId a = net.add_endpoint("A");
    const EndpointId b = net.add_endpoint("B");
    net.send(a, b, msg("x", 1));
    EXPECT_EQ(net.in_flight(), 1u);
    EXPECT_EQ(sim.pending(), 1u);
  }
  EXPECT_EQ(sim.pending(), 0u);
  EXPECT_EQ(sim.run(), RunStatus::kQueueEmpty);
}

}  // namespace
}  // namespace tstsim::des
