#include "carrier/custody.h"

#include <algorithm>
#include <utility>

#include "common/error.h"

namespace tstsim::carrier {

std::string to_string(const Location& l) {
  switch (l.kind) {
    case Location::Kind::kPlace:
      return "place:" + l.holder;
    case Location::Kind::kSlot:
      return "slot:" + l.holder + "#" + std::to_string(l.slot);
    case Location::Kind::kPlatform:
      return "platform:" + l.holder;
    case Location::Kind::kLost:
      return "lost";
  }
  return "?";
}

const char* to_string(CustodyStatus s) noexcept {
  switch (s) {
    case CustodyStatus::kOk:
      return "ok";
    case CustodyStatus::kUnknownItem:
      return "unknown item";
    case CustodyStatus::kDuplicateItem:
      return "duplicate item";
    case CustodyStatus::kWrongSource:
      return "item is not where the transition starts";
    case CustodyStatus::kBadName:
      return "empty name";
    case CustodyStatus::kSlotOutOfRange:
      return "slot out of range";
    case CustodyStatus::kSlotOccupied:
      return "slot occupied";
    case CustodyStatus::kPlatformFull:
      return "platform full";
    case CustodyStatus::kCarrierNotGrounded:
      return "carrier not at a place";
    case CustodyStatus::kLostIsFinal:
      return "item is lost";
    case CustodyStatus::kTimeWentBackwards:
      return "time went backwards";
  }
  return "?";
}

CustodyLedger::CustodyLedger(int boxes_per_platform) : boxes_per_platform_(boxes_per_platform) {
  TSTSIM_DEMAND(boxes_per_platform >= 0);
}

CustodyStatus CustodyLedger::precheck_time(std::int64_t t_ns) const {
  if (!history_.empty() && t_ns < history_.back().t_ns) return CustodyStatus::kTimeWentBackwards;
  return CustodyStatus::kOk;
}

void CustodyLedger::record(std::int64_t t_ns, const std::string& item, bool is_carrier,
                           const Location& from, const Location& to, std::string reason) {
  last_change_[item] = history_.size();
  history_.push_back({t_ns, item, is_carrier, from, to, std::move(reason)});
  demand_consistent();
}

CustodyStatus CustodyLedger::add_box(const std::string& box, const std::string& place,
                                     std::int64_t t_ns) {
  if (box.empty() || place.empty()) return CustodyStatus::kBadName;
  if (boxes_.count(box) || carriers_.count(box)) return CustodyStatus::kDuplicateItem;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  boxes_[box] = Location::place(place);
  record(t_ns, box, false, Location::lost(), Location::place(place), "add");
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::add_carrier(const std::string& carrier, int slot_count,
                                         const std::string& place, std::int64_t t_ns) {
  if (carrier.empty() || place.empty()) return CustodyStatus::kBadName;
  if (slot_count < 0) return CustodyStatus::kSlotOutOfRange;
  if (boxes_.count(carrier) || carriers_.count(carrier)) return CustodyStatus::kDuplicateItem;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  carriers_[carrier] = CarrierEntry{Location::place(place),
                                    std::vector<std::string>(static_cast<std::size_t>(slot_count))};
  record(t_ns, carrier, true, Location::lost(), Location::place(place), "add");
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::pick(const std::string& box, const std::string& platform,
                                  std::int64_t t_ns) {
  auto it = boxes_.find(box);
  if (it == boxes_.end()) return CustodyStatus::kUnknownItem;
  if (platform.empty()) return CustodyStatus::kBadName;
  if (it->second.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (it->second.kind != Location::Kind::kPlace) return CustodyStatus::kWrongSource;
  if (count(Location::Kind::kPlatform, platform) >= boxes_per_platform_)
    return CustodyStatus::kPlatformFull;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  const Location from = it->second;
  it->second = Location::platform(platform);
  record(t_ns, box, false, from, it->second, "pick");
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::load(const std::string& box, const std::string& carrier, int slot,
                                  std::int64_t t_ns) {
  auto it = boxes_.find(box);
  auto ct = carriers_.find(carrier);
  if (it == boxes_.end() || ct == carriers_.end()) return CustodyStatus::kUnknownItem;
  if (it->second.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (it->second.kind != Location::Kind::kPlatform) return CustodyStatus::kWrongSource;
  if (ct->second.at.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (ct->second.at.kind != Location::Kind::kPlace) return CustodyStatus::kCarrierNotGrounded;
  if (slot < 0 || slot >= static_cast<int>(ct->second.slots.size()))
    return CustodyStatus::kSlotOutOfRange;
  auto& cell = ct->second.slots[static_cast<std::size_t>(slot)];
  if (!cell.empty()) return CustodyStatus::kSlotOccupied;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  const Location from = it->second;
  cell = box;
  it->second = Location::in_slot(carrier, slot);
  record(t_ns, box, false, from, it->second, "load");
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::unload(const std::string& box, const std::string& platform,
                                    std::int64_t t_ns) {
  auto it = boxes_.find(box);
  if (it == boxes_.end()) return CustodyStatus::kUnknownItem;
  if (platform.empty()) return CustodyStatus::kBadName;
  if (it->second.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (it->second.kind != Location::Kind::kSlot) return CustodyStatus::kWrongSource;
  auto ct = carriers_.find(it->second.holder);
  TSTSIM_DEMAND(ct != carriers_.end());
  if (ct->second.at.kind != Location::Kind::kPlace) return CustodyStatus::kCarrierNotGrounded;
  if (count(Location::Kind::kPlatform, platform) >= boxes_per_platform_)
    return CustodyStatus::kPlatformFull;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  const Location from = it->second;
  ct->second.slots[static_cast<std::size_t>(from.slot)].clear();
  it->second = Location::platform(platform);
  record(t_ns, box, false, from, it->second, "unload");
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::drop(const std::string& box, const std::string& place,
                                  std::int64_t t_ns) {
  auto it = boxes_.find(box);
  if (it == boxes_.end()) return CustodyStatus::kUnknownItem;
  if (place.empty()) return CustodyStatus::kBadName;
  if (it->second.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (it->second.kind != Location::Kind::kPlatform) return CustodyStatus::kWrongSource;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  const Location from = it->second;
  it->second = Location::place(place);
  record(t_ns, box, false, from, it->second, "drop");
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::mark_lost(const std::string& box, std::int64_t t_ns,
                                       const std::string& reason) {
  auto it = boxes_.find(box);
  if (it == boxes_.end()) return CustodyStatus::kUnknownItem;
  if (it->second.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  const Location from = it->second;
  if (from.kind == Location::Kind::kSlot) {
    carriers_.at(from.holder).slots[static_cast<std::size_t>(from.slot)].clear();
  }
  it->second = Location::lost();
  record(t_ns, box, false, from, it->second, reason.empty() ? "lost" : reason);
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::attach(const std::string& carrier, const std::string& platform,
                                    std::int64_t t_ns) {
  auto ct = carriers_.find(carrier);
  if (ct == carriers_.end()) return CustodyStatus::kUnknownItem;
  if (platform.empty()) return CustodyStatus::kBadName;
  if (ct->second.at.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (ct->second.at.kind != Location::Kind::kPlace) return CustodyStatus::kWrongSource;
  if (carrier_on(platform)) return CustodyStatus::kPlatformFull;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  const Location from = ct->second.at;
  ct->second.at = Location::platform(platform);
  record(t_ns, carrier, true, from, ct->second.at, "attach");
  return CustodyStatus::kOk;
}

CustodyStatus CustodyLedger::detach(const std::string& carrier, const std::string& place,
                                    std::int64_t t_ns) {
  auto ct = carriers_.find(carrier);
  if (ct == carriers_.end()) return CustodyStatus::kUnknownItem;
  if (place.empty()) return CustodyStatus::kBadName;
  if (ct->second.at.kind == Location::Kind::kLost) return CustodyStatus::kLostIsFinal;
  if (ct->second.at.kind != Location::Kind::kPlatform) return CustodyStatus::kWrongSource;
  if (auto s = precheck_time(t_ns); s != CustodyStatus::kOk) return s;
  const Location from = ct->second.at;
  ct->second.at = Location::place(place);
  record(t_ns, carrier, true, from, ct->second.at, "detach");
  return CustodyStatus::kOk;
}

std::vector<std::string> CustodyLedger::platform_lost(const std::string& platform,
                                                      std::int64_t t_ns) {
  if (!history_.empty()) t_ns = std::max(t_ns, history_.back().t_ns);
  const std::string reason = "lost with " + platform;
  std::vector<std::string> lost;
  for (const std::string& b : boxes_on(platform)) {
    TSTSIM_DEMAND(mark_lost(b, t_ns, reason) == CustodyStatus::kOk);
    lost.push_back(b);
  }
  if (auto c = carrier_on(platform)) {
    CarrierEntry& ce = carriers_.at(*c);
    // The boxes stay recorded in their slots' history: each becomes lost, then the carrier.
    for (const std::string& b : std::vector<std::string>(ce.slots)) {
      if (b.empty()) continue;
      TSTSIM_DEMAND(mark_lost(b, t_ns, reason) == CustodyStatus::kOk);
      lost.push_back(b);
    }
    const Location from = ce.at;
    ce.at = Location::lost();
    record(t_ns, *c, true, from, ce.at, reason);
  }
  return lost;
}

std::optional<Location> CustodyLedger::where(const std::string& box) const {
  auto it = boxes_.find(box);
  if (it == boxes_.end()) return std::nullopt;
  return it->second;
}

std::optional<Location> CustodyLedger::where_carrier(const std::string& carrier) const {
  auto ct = carriers_.find(carrier);
  if (ct == carriers_.end()) return std::nullopt;
  return ct->second.at;
}

std::optional<Location> CustodyLedger::physical(const std::string& box) const {
  auto l = where(box);
  if (l && l->kind == Location::Kind::kSlot) return carriers_.at(l->holder).at;
  return l;
}

std::optional<std::string> CustodyLedger::box_in_slot(const std::string& carrier, int slot) const {
  auto ct = carriers_.find(carrier);
  if (ct == carriers_.end() || slot < 0 || slot >= static_cast<int>(ct->second.slots.size()))
    return std::nullopt;
  const std::string& b = ct->second.slots[static_cast<std::size_t>(slot)];
  if (b.empty()) return std::nullopt;
  return b;
}

std::vector<std::string> CustodyLedger::boxes_on(const std::string& platform) const {
  std::vector<std::string> out;
  for (const auto& [id, l] : boxes_)
    if (l.kind == Location::Kind::kPlatform && l.holder == platform) out.push_back(id);
  return out;
}

std::optional<std::string> CustodyLedger::carrier_on(const std::string& platform) const {
  for (const auto& [id, c] : carriers_)
    if (c.at.kind == Location::Kind::kPlatform && c.at.holder == platform) return id;
  return std::nullopt;
}

std::vector<std::string> CustodyLedger::boxes() const {
  std::vector<std::string> out;
  out.reserve(boxes_.size());
  for (const auto& [id, l] : boxes_) out.push_back(id);
  return out;
}

int CustodyLedger::count(Location::Kind kind, const std::string& holder) const {
  int n = 0;
  for (const auto& [id, l] : boxes_)
    if (l.kind == kind && (holder.empty() || l.holder == holder)) ++n;
  return n;
}

bool CustodyLedger::check(std::string* why) const {
  auto bad = [why](std::string msg) {
    if (why != nullptr) *why = std::move(msg);
    return false;
  };
  // Boxes per platform, counted without allocating in the common case (few platforms).
  std::vector<std::pair<const std::string*, int>> per_platform;
  per_platform.reserve(8);
  auto platform_count = [&per_platform](const std::string& p) -> int& {
    for (auto& [name, n] : per_platform)
      if (*name == p) return n;
    return per_platform.emplace_back(&p, 0).second;
  };
  for (const auto& [id, l] : boxes_) {
    switch (l.kind) {
      case Location::Kind::kPlace:
      case Location::Kind::kPlatform:
        if (l.holder.empty() || l.slot != -1) return bad("box " + id + " has a malformed location");
        if (l.kind == Location::Kind::kPlatform && ++platform_count(l.holder) > boxes_per_platform_)
          return bad("platform " + l.holder + " holds too many boxes");
        break;
      case Location::Kind::kSlot: {
        auto ct = carriers_.find(l.holder);
        if (ct == carriers_.end()) return bad("box " + id + " in unknown carrier " + l.holder);
        if (l.slot < 0 || l.slot >= static_cast<int>(ct->second.slots.size()))
          return bad("box " + id + " in a slot out of range");
        // The slot table names one box per slot, so agreeing with it rules out two boxes in
        // one slot.
        if (ct->second.slots[static_cast<std::size_t>(l.slot)] != id)
          return bad("slot table disagrees with box " + id);
        break;
      }
      case Location::Kind::kLost:
        if (!l.holder.empty() || l.slot != -1) return bad("lost box " + id + " has a holder");
        break;
    }
  }
  std::vector<const std::string*> carrying;
  for (const auto& [cid, c] : carriers_) {
    if (c.at.kind == Location::Kind::kSlot) return bad("carrier " + cid + " is in a slot");
    if (c.at.kind != Location::Kind::kLost && c.at.holder.empty())
      return bad("carrier " + cid + " has a malformed location");
    if (c.at.kind == Location::Kind::kPlatform) {
      for (const std::string* h : carrying)
        if (*h == c.at.holder) return bad("platform " + c.at.holder + " holds two carriers");
      carrying.push_back(&c.at.holder);
    }
    for (std::size_t s = 0; s < c.slots.size(); ++s) {
      const std::string& b = c.slots[s];
      if (b.empty()) continue;
      auto it = boxes_.find(b);
      if (it == boxes_.end() || it->second != Location::in_slot(cid, static_cast<int>(s)))
        return bad("slot " + cid + "#" + std::to_string(s) + " names box " + b +
                   " which is elsewhere");
    }
  }
  // Each item's last history entry ends where the item is (the history replays to the state;
  // the full replay is checked in the tests).
  if (last_change_.size() != boxes_.size() + carriers_.size()) return bad("history index size");
  for (const auto& [id, l] : boxes_) {
    auto it = last_change_.find(id);
    if (it == last_change_.end() || history_[it->second].is_carrier || history_[it->second].to != l)
      return bad("history of box " + id + " does not end at " + to_string(l));
  }
  for (const auto& [cid, c] : carriers_) {
    auto it = last_change_.find(cid);
    if (it == last_change_.end() || !history_[it->second].is_carrier ||
        history_[it->second].to != c.at)
      return bad("history of carrier " + cid + " does not end at " + to_string(c.at));
  }
  return true;
}

void CustodyLedger::demand_consistent() const {
  std::string why;
  const bool ok = check(&why);
  TSTSIM_DEMAND_MSG(ok, why.c_str());
}

}  // namespace tstsim::carrier
