// Tests of carrier/custody.h: the box-custody ledger, its transitions and its invariant.
#include "carrier/custody.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace tstsim::carrier {
namespace {

using K = Location::Kind;
constexpr CustodyStatus kOk = CustodyStatus::kOk;

CustodyLedger mission() {
  CustodyLedger l;
  EXPECT_EQ(l.add_carrier("C1", 4, "depot", 0), kOk);
  for (const char* b : {"B1", "B2", "B3", "B4", "B5"}) EXPECT_EQ(l.add_box(b, "depot", 0), kOk);
  return l;
}

TEST(CustodyLedgerTest, CaseStudyLifecycle) {
  CustodyLedger l = mission();
  EXPECT_EQ(l.pick("B1", "P1", 10), kOk);
  EXPECT_EQ(*l.where("B1"), Location::platform("P1"));
  EXPECT_EQ(l.load("B1", "C1", 0, 20), kOk);
  EXPECT_EQ(*l.where("B1"), Location::in_slot("C1", 0));
  EXPECT_EQ(*l.box_in_slot("C1", 0), "B1");
  EXPECT_EQ(l.pick("B2", "P2", 20), kOk);
  EXPECT_EQ(l.load("B2", "C1", 0, 30), CustodyStatus::kSlotOccupied);
  EXPECT_EQ(*l.where("B2"), Location::platform("P2"));  // unchanged
  EXPECT_EQ(l.load("B2", "C1", 1, 30), kOk);

  EXPECT_EQ(l.attach("C1", "P1", 40), kOk);
  EXPECT_EQ(*l.physical("B1"), Location::platform("P1"));  // travels with the carrier
  EXPECT_EQ(*l.where("B1"), Location::in_slot("C1", 0));
  EXPECT_EQ(l.unload("B1", "P3", 50), CustodyStatus::kCarrierNotGrounded);
  EXPECT_EQ(l.detach("C1", "S-area", 60), kOk);
  EXPECT_EQ(*l.physical("B1"), Location::place("S-area"));
  EXPECT_EQ(l.unload("B1", "P3", 70), kOk);
  EXPECT_FALSE(l.box_in_slot("C1", 0).has_value());
  EXPECT_EQ(l.drop("B1", "S1", 80), kOk);
  EXPECT_EQ(*l.where("B1"), Location::place("S1"));

  EXPECT_TRUE(l.check());
  EXPECT_EQ(l.count(K::kPlace), 4);  // B1 at S1, B3..B5 at the depot
  EXPECT_EQ(l.count(K::kPlace, "depot"), 3);
  EXPECT_EQ(l.count(K::kSlot), 1);
  // History: 6 additions + 8 changes, in time order, each naming its source.
  ASSERT_EQ(l.history().size(), 6u + 8u);
  const CustodyChange& last = l.history().back();
  EXPECT_EQ(last.item, "B1");
  EXPECT_EQ(last.from, Location::platform("P3"));
  EXPECT_EQ(last.to, Location::place("S1"));
  EXPECT_EQ(last.t_ns, 80);
  EXPECT_EQ(to_string(Location::in_slot("C1", 2)), "slot:C1#2");
  EXPECT_EQ(to_string(Location::lost()), "lost");
}

TEST(CustodyLedgerTest, IllegalTransitionsAreRejectedAndChangeNothing) {
  CustodyLedger l = mission();
  const auto before = l.history().size();
  EXPECT_EQ(l.drop("B1", "S1", 1), CustodyStatus::kWrongSource);     // not on a platform
  EXPECT_EQ(l.load("B1", "C1", 0, 1), CustodyStatus::kWrongSource);  // not on a platform
  EXPECT_EQ(l.unload("B1", "P1", 1), CustodyStatus::kWrongSource);   // not in a slot
  EXPECT_EQ(l.pick("B9", "P1", 1), CustodyStatus::kUnknownItem);
  EXPECT_EQ(l.pick("B1", "", 1), CustodyStatus::kBadName);
  EXPECT_EQ(l.add_box("B1", "depot", 1), CustodyStatus::kDuplicateItem);
  EXPECT_EQ(l.add_box("C1", "depot", 1), CustodyStatus::kDuplicateItem);
  EXPECT_EQ(l.detach("C1", "S1", 1), CustodyStatus::kWrongSource);  // not attached
  EXPECT_EQ(l.history().size(), before);

  EXPECT_EQ(l.pick("B1", "P1", 5), kOk);
  EXPECT_EQ(l.pick("B1", "P2", 6), CustodyStatus::kWrongSource);   // never two places
  EXPECT_EQ(l.pick("B2", "P1", 6), CustodyStatus::kPlatformFull);  // one box per hook
  EXPECT_EQ(l.load("B1", "C1", 4, 6), CustodyStatus::kSlotOutOfRange);
  EXPECT_EQ(l.load("B1", "C1", -1, 6), CustodyStatus::kSlotOutOfRange);
  EXPECT_EQ(l.drop("B1", "S1", 4), CustodyStatus::kTimeWentBackwards);
  EXPECT_EQ(l.attach("C1", "P2", 7), kOk);
  EXPECT_EQ(l.load("B1", "C1", 0, 8), CustodyStatus::kCarrierNotGrounded);
  EXPECT_EQ(l.attach("C1", "P3", 8), CustodyStatus::kWrongSource);
  EXPECT_EQ(*l.where("B1"), Location::platform("P1"));

  EXPECT_EQ(l.mark_lost("B1", 9, "test"), kOk);
  EXPECT_EQ(l.mark_lost("B1", 9, "test"), CustodyStatus::kLostIsFinal);
  EXPECT_EQ(l.drop("B1", "S1", 9), CustodyStatus::kLostIsFinal);
  EXPECT_TRUE(l.check());
}

TEST(CustodyLedgerTest, CrashedPlatformLosesItsBoxesAndCarrier) {
  CustodyLedger l = mission();
  ASSERT_EQ(l.pick("B1", "P1", 1), kOk);
  ASSERT_EQ(l.load("B1", "C1", 2, 2), kOk);
  ASSERT_EQ(l.pick("B2", "P1", 3), kOk);
  ASSERT_EQ(l.attach("C1", "P1", 4), kOk);
  ASSERT_EQ(l.pick("B3", "P2", 4), kOk);
  const std::vector<std::string> lost = l.platform_lost("P1", 100);
  EXPECT_EQ(lost, (std::vector<std::string>{"B2", "B1"}));
  EXPECT_EQ(*l.where("B1"), Location::lost());
  EXPECT_EQ(*l.where("B2"), Location::lost());
  EXPECT_EQ(*l.where_carrier("C1"), Location::lost());
  EXPECT_EQ(*l.where("B3"), Location::platform("P2"));  // other platforms unaffected
  EXPECT_FALSE(l.box_in_slot("C1", 2).has_value());
  EXPECT_EQ(l.history().back().reason, "lost with P1");
  EXPECT_EQ(l.attach("C1", "P2", 101), CustodyStatus::kLostIsFinal);
  EXPECT_TRUE(l.check());
  EXPECT_TRUE(l.platform_lost("P9", 102).empty());
}

// Property test against an independent oracle: replaying the history from scratch must give
// every item's current location, and the box count over all location kinds is constant.
TEST(CustodyLedgerTest, RandomOperationsKeepTheInvariant) {
  CustodyLedger l(2);
  const std::vector<std::string> boxes = {"B1", "B2", "B3", "B4", "B5", "B6"};
  const std::vector<std::string> carriers = {"C1", "C2"};
  const std::vector<std::string> platforms = {"P1", "P2", "P3"};
  const std::vector<std::string> places = {"depot", "S1", "S2"};
  ASSERT_EQ(l.add_carrier("C1", 3, "depot", 0), kOk);
  ASSERT_EQ(l.add_carrier("C2", 2, "S1", 0), kOk);
  for (const auto& b : boxes) ASSERT_EQ(l.add_box(b, "depot", 0), kOk);

  std::uint64_t x = 12345;
  auto rnd = [&x](std::size_t n) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::size_t>((x >> 33) % n);
  };
  int accepted = 0;
  for (int step = 1; step <= 4000; ++step) {
    const std::string& b = boxes[rnd(boxes.size())];
    const std::string& c = carriers[rnd(carriers.size())];
    const std::string& p = platforms[rnd(platforms.size())];
    const std::string& place = places[rnd(places.size())];
    CustodyStatus s = kOk;
    switch (rnd(8)) {
      case 0:
        s = l.pick(b, p, step);
        break;
      case 1:
        s = l.load(b, c, static_cast<int>(rnd(4)), step);
        break;
      case 2:
        s = l.unload(b, p, step);
        break;
      case 3:
        s = l.drop(b, place, step);
        break;
      case 4:
        s = l.attach(c, p, step);
        break;
      case 5:
        s = l.detach(c, place, step);
        break;
      case 6:
        s = rnd(50) == 0 ? l.mark_lost(b, step, "random") : kOk;
        break;
      case 7:
        if (rnd(200) == 0) l.platform_lost(p, step);
        break;
    }
    accepted += s == kOk;
    std::string why;
    ASSERT_TRUE(l.check(&why)) << why;
    int total = 0;
    for (K k : {K::kPlace, K::kSlot, K::kPlatform, K::kLost}) total += l.count(k);
    ASSERT_EQ(total, static_cast<int>(boxes.size()));
  }
  EXPECT_GT(accepted, 500);
  std::map<std::string, Location> replay;
  for (const CustodyChange& ch : l.history()) {
    auto it = replay.find(ch.item);
    if (it != replay.end()) {
      ASSERT_EQ(it->second, ch.from) << "change of " << ch.item << " does not start where it was";
    }
    replay[ch.item] = ch.to;
  }
  for (const auto& b : boxes) EXPECT_EQ(replay.at(b), *l.where(b));
  for (const auto& c : carriers) EXPECT_EQ(replay.at(c), *l.where_carrier(c));
}

}  // namespace
}  // namespace tstsim::carrier
