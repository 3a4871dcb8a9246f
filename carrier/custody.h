#pragma once
// Box custody: where every relief box is, at every instant. A box is always in exactly one of
//   at a place (depot, survivor, any named spot), in a slot of a carrier, on a platform (hanging
//   from its hook), or lost (in the hands of a crashed platform, with a reason)
// — never nowhere, never two places. Carriers are tracked too (at a place, on a platform, lost),
// because a box in a slot goes where its carrier goes.
//
// The ledger is pure bookkeeping (no physics): every transition names its source and checks it,
// a rejected transition returns a status and changes nothing, an accepted one is appended to the
// history with its time, and the whole invariant is re-checked after it (TSTSIM_DEMAND: a failure
// there is a bug in the ledger, not bad input).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tstsim::carrier {

/// Where a box or a carrier is.
struct Location {
  enum class Kind { kPlace, kSlot, kPlatform, kLost };
  Kind kind = Kind::kLost;
  std::string holder;  ///< Place name, carrier id (kSlot) or platform name; empty when lost.
  int slot = -1;       ///< Slot index for kSlot, else -1.

  [[nodiscard]] static Location place(std::string name) {
    return {Kind::kPlace, std::move(name), -1};
  }
  [[nodiscard]] static Location in_slot(std::string carrier, int slot) {
    return {Kind::kSlot, std::move(carrier), slot};
  }
  [[nodiscard]] static Location platform(std::string name) {
    return {Kind::kPlatform, std::move(name), -1};
  }
  [[nodiscard]] static Location lost() { return {Kind::kLost, {}, -1}; }

  friend bool operator==(const Location&, const Location&) = default;
};

/// "place:depot", "slot:C1#2", "platform:P1", "lost" (stable: used in mission logs).
[[nodiscard]] std::string to_string(const Location& l);

/// Outcome of a ledger operation. Everything but kOk leaves the ledger unchanged.
enum class CustodyStatus {
  kOk,
  kUnknownItem,    ///< No such box / carrier.
  kDuplicateItem,  ///< add_box / add_carrier with an id already used (by a box or carrier).
  kWrongSource,    ///< The item is not where this transition starts from.
  kBadName,        ///< Empty place / platform / carrier name.
  kSlotOutOfRange,
  kSlotOccupied,
  kPlatformFull,        ///< The platform already holds as many boxes / carriers as it can.
  kCarrierNotGrounded,  ///< Slots are loaded and unloaded only while the carrier is at a place.
  kLostIsFinal,         ///< A lost item never comes back.
  kTimeWentBackwards,   ///< t_ns earlier than the last recorded change.
};
[[nodiscard]] const char* to_string(CustodyStatus s) noexcept;

/// One accepted change, in the order applied.
struct CustodyChange {
  std::int64_t t_ns = 0;
  std::string item;  ///< Box or carrier id.
  bool is_carrier = false;
  Location from, to;
  std::string reason;  ///< e.g. "pick", "load", "crash of P2".
};

/// The ledger of every box and carrier. Times are DES nanoseconds, non-decreasing.
class CustodyLedger final {
 public:
  /// `boxes_per_platform`: how many boxes one platform can hold on its hook at once.
  explicit CustodyLedger(int boxes_per_platform = 1);

  // --- registration (at mission start, or when a box appears) ---
  [[nodiscard]] CustodyStatus add_box(const std::string& box, const std::string& place,
                                      std::int64_t t_ns);
  [[nodiscard]] CustodyStatus add_carrier(const std::string& carrier, int slot_count,
                                          const std::string& place, std::int64_t t_ns);

  // --- box transitions ---
  /// place -> platform (pick a box at the depot).
  [[nodiscard]] CustodyStatus pick(const std::string& box, const std::string& platform,
                                   std::int64_t t_ns);
  /// platform -> slot of a grounded carrier (load it into the carrier).
  [[nodiscard]] CustodyStatus load(const std::string& box, const std::string& carrier, int slot,
                                   std::int64_t t_ns);
  /// slot of a grounded carrier -> platform (take it out of the carrier).
  [[nodiscard]] CustodyStatus unload(const std::string& box, const std::string& platform,
                                     std::int64_t t_ns);
  /// platform -> place (deliver / drop it).
  [[nodiscard]] CustodyStatus drop(const std::string& box, const std::string& place,
                                   std::int64_t t_ns);
  /// anything but lost -> lost, with a reason.
  [[nodiscard]] CustodyStatus mark_lost(const std::string& box, std::int64_t t_ns,
                                        const std::string& reason);

  // --- carrier transitions ---
  /// place -> platform (the platform picks the carrier up; it carries its boxes along).
  [[nodiscard]] CustodyStatus attach(const std::string& carrier, const std::string& platform,
                                     std::int64_t t_ns);
  /// platform -> place (set down on arrival).
  [[nodiscard]] CustodyStatus detach(const std::string& carrier, const std::string& place,
                                     std::int64_t t_ns);

  /// A platform crashed: every box on it, its carrier and the boxes in that carrier's slots
  /// become lost (reason "lost with PLATFORM"). Returns the ids of the boxes now lost. Never
  /// rejected (t_ns earlier than the last change is clamped to it).
  std::vector<std::string> platform_lost(const std::string& platform, std::int64_t t_ns);

  // --- queries ---
  /// Where `box` is (nullopt if unknown).
  [[nodiscard]] std::optional<Location> where(const std::string& box) const;
  [[nodiscard]] std::optional<Location> where_carrier(const std::string& carrier) const;
  /// Where the box physically is: a box in a slot reports the carrier's location (a place, a
  /// platform, or lost); otherwise the same as where().
  [[nodiscard]] std::optional<Location> physical(const std::string& box) const;
  /// Box in `slot` of `carrier`, if any.
  [[nodiscard]] std::optional<std::string> box_in_slot(const std::string& carrier, int slot) const;
  /// Boxes on `platform`'s hook, in id order.
  [[nodiscard]] std::vector<std::string> boxes_on(const std::string& platform) const;
  /// Carrier held by `platform`, if any.
  [[nodiscard]] std::optional<std::string> carrier_on(const std::string& platform) const;
  /// All box ids, sorted.
  [[nodiscard]] std::vector<std::string> boxes() const;
  /// Number of boxes whose where() has this kind (and this holder, if non-empty).
  [[nodiscard]] int count(Location::Kind kind, const std::string& holder = {}) const;
  [[nodiscard]] const std::vector<CustodyChange>& history() const noexcept { return history_; }
  /// Number of accepted changes so far (grows by one per change): the ledger, and so its
  /// invariant, can only change when this does.
  [[nodiscard]] std::size_t version() const noexcept { return history_.size(); }

  /// The full invariant: every item at exactly one valid location (non-empty holder for places
  /// and platforms, an existing carrier and an in-range slot for slots), each slot holding at most
  /// one box and the slot table agreeing with the boxes' locations, platform capacities
  /// respected, carriers never in slots, and every item's last history entry ending where the
  /// item is. Returns false and a reason in `why` when it does not hold.
  [[nodiscard]] bool check(std::string* why = nullptr) const;
  /// TSTSIM_DEMAND(check()): call at every step of whole-mission tests.
  void demand_consistent() const;

 private:
  struct CarrierEntry {
    Location at;
    std::vector<std::string> slots;  // "" = empty
  };
  CustodyStatus precheck_time(std::int64_t t_ns) const;
  void record(std::int64_t t_ns, const std::string& item, bool is_carrier, const Location& from,
              const Location& to, std::string reason);

  int boxes_per_platform_;
  std::map<std::string, Location> boxes_;
  std::map<std::string, CarrierEntry> carriers_;
  std::vector<CustodyChange> history_;
  std::map<std::string, std::size_t> last_change_;  // item -> index of its last history entry
};

}  // namespace tstsim::carrier
