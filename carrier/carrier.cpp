#include "carrier/carrier.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace tstsim::carrier {

const char* to_string(CargoStatus s) noexcept {
  switch (s) {
    case CargoStatus::kOk:
      return "ok";
    case CargoStatus::kUnknownPlatform:
      return "unknown platform";
    case CargoStatus::kUnknownItem:
      return "unknown item";
    case CargoStatus::kPlatformFailed:
      return "platform failed";
    case CargoStatus::kOutOfReach:
      return "out of reach";
    case CargoStatus::kRejected:
      return "rejected by custody ledger";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Carrier

Carrier::Carrier(vehicles::PhysicsWorld& world, std::string id, CarrierParams params,
                 const Eigen::Vector3d& centre_m)
    : id_(std::move(id)), params_(std::move(params)), body_(world.create_body()) {
  TSTSIM_DEMAND(params_.empty_mass_kg > 0 && params_.slot_count >= 0);
  slots_.assign(static_cast<std::size_t>(params_.slot_count), nullptr);
  dMass m;
  dMassSetBoxTotal(&m, params_.empty_mass_kg, params_.size_m.x(), params_.size_m.y(),
                   params_.size_m.z());
  dBodySetMass(body_.id(), &m);
  dBodySetKinematic(body_.id());
  dBodyDisable(body_.id());
  body_.set_position(centre_m);
}

Box* Carrier::box_in(int slot) const {
  if (slot < 0 || slot >= slot_count()) return nullptr;
  return slots_[static_cast<std::size_t>(slot)];
}

double Carrier::mass_kg() const {
  double m = params_.empty_mass_kg;
  for (const Box* b : slots_)
    if (b != nullptr) m += b->mass_kg();
  return m;
}

Eigen::Matrix3d Carrier::inertia_kgm2() const {
  Eigen::Matrix3d I = cuboid_inertia(params_.empty_mass_kg, params_.size_m);
  for (int i = 0; i < slot_count(); ++i) {
    const Box* b = slots_[static_cast<std::size_t>(i)];
    if (b == nullptr) continue;
    const Eigen::Vector3d r = slot_offset(i);
    I += b->inertia_kgm2() +
         b->mass_kg() * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  return I;
}

Eigen::Vector3d Carrier::slot_offset(int slot) const {
  const double pitch = params_.size_m.x() / std::max(1, params_.slot_count);
  return Eigen::Vector3d(-0.5 * params_.size_m.x() + pitch * (slot + 0.5), 0, 0);
}

void Carrier::set_pose(const Eigen::Vector3d& c, const Eigen::Quaterniond& q) {
  body_.set_position(c);
  body_.set_orientation(q);
}

void Carrier::sync(const vehicles::GroundHeightFn& ground) {
  if (host_ != nullptr) {
    const Eigen::Quaterniond q = host_->orientation();
    Eigen::Vector3d c = host_->position() + q * params_.hang_offset_m;
    // Resting on the ground under a landed (or very low) host; the terrain is only looked up
    // when the host is close to it.
    if (host_->ground_clearance_m() < 5.0)
      c.z() = std::max(c.z(), ground(c.x(), c.y()) + 0.5 * params_.size_m.z());
    set_pose(c, q);
  }
  const Eigen::Vector3d c = position();
  const Eigen::Quaterniond q = orientation();
  for (int i = 0; i < slot_count(); ++i) {
    Box* b = slots_[static_cast<std::size_t>(i)];
    if (b != nullptr) b->set_pose(c + q * slot_offset(i), q);
  }
}

// ---------------------------------------------------------------------------------------------
// CargoSystem

CargoSystem::CargoSystem(vehicles::PhysicsWorld& world, vehicles::GroundHeightFn ground,
                         CargoParams params)
    : world_(world),
      ground_(std::move(ground)),
      params_(std::move(params)),
      ledger_(params_.boxes_per_platform) {
  TSTSIM_DEMAND(static_cast<bool>(ground_));
  world_.add_participant(this);
}

CargoSystem::~CargoSystem() { world_.remove_participant(this); }

Eigen::Vector3d CargoSystem::on_ground(const Eigen::Vector2d& xy, double half_height) const {
  return {xy.x(), xy.y(), ground_(xy.x(), xy.y()) + half_height};
}

Box& CargoSystem::add_box(const std::string& id, const BoxParams& params, const std::string& place,
                          const Eigen::Vector2d& xy) {
  const CustodyStatus s = ledger_.add_box(id, place, world_.now_ns());
  if (s != CustodyStatus::kOk)
    throw InputError("box '" + id + "'", std::string("cannot add box: ") + to_string(s));
  auto b = std::make_unique<Box>(world_, id, params, on_ground(xy, 0.5 * params.size_m.z()));
  box_keys_[id] = next_key_++;
  return *(boxes_[id] = std::move(b));
}

Carrier& CargoSystem::add_carrier(const std::string& id, const CarrierParams& params,
                                  const std::string& place, const Eigen::Vector2d& xy) {
  const CustodyStatus s = ledger_.add_carrier(id, params.slot_count, place, world_.now_ns());
  if (s != CustodyStatus::kOk)
    throw InputError("carrier '" + id + "'", std::string("cannot add carrier: ") + to_string(s));
  auto c = std::make_unique<Carrier>(world_, id, params, on_ground(xy, 0.5 * params.size_m.z()));
  c->payload_key_ = next_key_++;
  return *(carriers_[id] = std::move(c));
}

void CargoSystem::add_platform(vehicles::Helicopter& heli) {
  if (!platforms_.emplace(heli.name(), &heli).second)
    throw InputError("platform '" + heli.name() + "'", "duplicate platform name");
}

Box* CargoSystem::box(const std::string& id) const {
  auto it = boxes_.find(id);
  return it == boxes_.end() ? nullptr : it->second.get();
}

Carrier* CargoSystem::carrier(const std::string& id) const {
  auto it = carriers_.find(id);
  return it == carriers_.end() ? nullptr : it->second.get();
}

CargoResult CargoSystem::physical_check(const std::string& platform, const Eigen::Vector3d& item,
                                        vehicles::Helicopter** out) const {
  auto it = platforms_.find(platform);
  if (it == platforms_.end()) return {CargoStatus::kUnknownPlatform};
  vehicles::Helicopter& h = *it->second;
  if (h.failed()) return {CargoStatus::kPlatformFailed};
  const Eigen::Vector3d p = h.position();
  const double horizontal = (p.head<2>() - item.head<2>()).norm();
  const double above = p.z() - h.params().skid_height_m - item.z();
  if (horizontal > params_.reach_m || above > params_.max_hook_height_m)
    return {CargoStatus::kOutOfReach};
  *out = &h;
  return {};
}

CargoResult CargoSystem::pick_box(const std::string& id, const std::string& platform) {
  Box* b = box(id);
  if (b == nullptr) return {CargoStatus::kUnknownItem};
  vehicles::Helicopter* h = nullptr;
  if (auto r = physical_check(platform, b->position(), &h); !r.ok()) return r;
  if (auto s = ledger_.pick(id, platform, world_.now_ns()); s != CustodyStatus::kOk)
    return {CargoStatus::kRejected, s};
  h->attach_payload(box_keys_.at(id), b->mass_kg(), params_.box_hook_offset_m, b->inertia_kgm2());
  box_host_[id] = h;
  sync_all();
  return {};
}

CargoResult CargoSystem::load_box(const std::string& id, const std::string& carrier_id, int slot,
                                  const std::string& platform) {
  Box* b = box(id);
  Carrier* c = carrier(carrier_id);
  if (b == nullptr || c == nullptr) return {CargoStatus::kUnknownItem};
  vehicles::Helicopter* h = nullptr;
  if (auto r = physical_check(platform, c->position(), &h); !r.ok()) return r;
  // The box must be on this platform's hook (the ledger checks it is on *a* platform).
  auto bh = box_host_.find(id);
  if (bh == box_host_.end() || bh->second != h)
    return {CargoStatus::kRejected, CustodyStatus::kWrongSource};
  if (auto s = ledger_.load(id, carrier_id, slot, world_.now_ns()); s != CustodyStatus::kOk)
    return {CargoStatus::kRejected, s};
  h->detach_payload(box_keys_.at(id));
  box_host_.erase(bh);
  c->slots_[static_cast<std::size_t>(slot)] = b;
  sync_all();
  return {};
}

CargoResult CargoSystem::unload_box(const std::string& id, const std::string& platform) {
  Box* b = box(id);
  if (b == nullptr) return {CargoStatus::kUnknownItem};
  vehicles::Helicopter* h = nullptr;
  if (auto r = physical_check(platform, b->position(), &h); !r.ok()) return r;
  const auto from = ledger_.where(id);
  if (auto s = ledger_.unload(id, platform, world_.now_ns()); s != CustodyStatus::kOk)
    return {CargoStatus::kRejected, s};
  carrier(from->holder)->slots_[static_cast<std::size_t>(from->slot)] = nullptr;
  h->attach_payload(box_keys_.at(id), b->mass_kg(), params_.box_hook_offset_m, b->inertia_kgm2());
  box_host_[id] = h;
  sync_all();
  return {};
}

CargoResult CargoSystem::deliver_box(const std::string& id, const std::string& platform,
                                     const std::string& place) {
  Box* b = box(id);
  if (b == nullptr) return {CargoStatus::kUnknownItem};
  auto it = platforms_.find(platform);
  if (it == platforms_.end()) return {CargoStatus::kUnknownPlatform};
  vehicles::Helicopter* h = it->second;
  if (h->failed()) return {CargoStatus::kPlatformFailed};
  const Eigen::Vector3d below = on_ground(h->position().head<2>(), 0.0);
  if (h->position().z() - h->params().skid_height_m - below.z() > params_.max_hook_height_m)
    return {CargoStatus::kOutOfReach};
  auto bh = box_host_.find(id);
  if (bh == box_host_.end() || bh->second != h)
    return {CargoStatus::kRejected, CustodyStatus::kWrongSource};
  if (auto s = ledger_.drop(id, place, world_.now_ns()); s != CustodyStatus::kOk)
    return {CargoStatus::kRejected, s};
  h->detach_payload(box_keys_.at(id));
  box_host_.erase(bh);
  b->set_pose(on_ground(h->position().head<2>(), 0.5 * b->params().size_m.z()),
              Eigen::Quaterniond(
                  Eigen::AngleAxisd(vehicles::yaw_of(h->orientation()), Eigen::Vector3d::UnitZ())));
  return {};
}

CargoResult CargoSystem::attach_carrier(const std::string& carrier_id,
                                        const std::string& platform) {
  Carrier* c = carrier(carrier_id);
  if (c == nullptr) return {CargoStatus::kUnknownItem};
  vehicles::Helicopter* h = nullptr;
  if (auto r = physical_check(platform, c->position(), &h); !r.ok()) return r;
  if (auto s = ledger_.attach(carrier_id, platform, world_.now_ns()); s != CustodyStatus::kOk)
    return {CargoStatus::kRejected, s};
  h->attach_payload(c->payload_key_, c->mass_kg(), c->params().hang_offset_m, c->inertia_kgm2());
  c->host_ = h;
  sync_all();
  return {};
}

CargoResult CargoSystem::detach_carrier(const std::string& carrier_id, const std::string& place) {
  Carrier* c = carrier(carrier_id);
  if (c == nullptr) return {CargoStatus::kUnknownItem};
  vehicles::Helicopter* h = c->host_;
  if (h == nullptr) return {CargoStatus::kRejected, CustodyStatus::kWrongSource};
  if (h->failed()) return {CargoStatus::kPlatformFailed};
  const Eigen::Vector3d below = on_ground(h->position().head<2>(), 0.0);
  if (h->position().z() - h->params().skid_height_m - below.z() > params_.max_hook_height_m)
    return {CargoStatus::kOutOfReach};
  if (auto s = ledger_.detach(carrier_id, place, world_.now_ns()); s != CustodyStatus::kOk)
    return {CargoStatus::kRejected, s};
  h->detach_payload(c->payload_key_);
  c->host_ = nullptr;
  c->set_pose(on_ground(h->position().head<2>(), 0.5 * c->params().size_m.z()),
              Eigen::Quaterniond(
                  Eigen::AngleAxisd(vehicles::yaw_of(h->orientation()), Eigen::Vector3d::UnitZ())));
  c->sync(ground_);
  return {};
}

std::vector<std::string> CargoSystem::platform_lost(const std::string& platform) {
  std::vector<std::string> lost = ledger_.platform_lost(platform, world_.now_ns());
  auto it = platforms_.find(platform);
  if (it == platforms_.end()) return lost;
  vehicles::Helicopter* h = it->second;
  // Loads stay where the helicopter came down: set them on the ground below it.
  for (auto bh = box_host_.begin(); bh != box_host_.end();) {
    if (bh->second == h) {
      h->detach_payload(box_keys_.at(bh->first));
      Box* b = box(bh->first);
      b->set_pose(on_ground(h->position().head<2>(), 0.5 * b->params().size_m.z()),
                  b->orientation());
      bh = box_host_.erase(bh);
    } else {
      ++bh;
    }
  }
  for (auto& [id, c] : carriers_) {
    if (c->host_ != h) continue;
    h->detach_payload(c->payload_key_);
    c->host_ = nullptr;
    c->set_pose(on_ground(h->position().head<2>(), 0.5 * c->params().size_m.z()), c->orientation());
    // The ledger no longer has its boxes in the slots; the bodies lie with the carrier.
    c->sync(ground_);
    for (Box*& b : c->slots_) b = nullptr;
  }
  return lost;
}

void CargoSystem::sync_all() {
  for (auto& [id, c] : carriers_)
    if (c->host_ != nullptr) c->sync(ground_);
  for (auto& [id, h] : box_host_) {
    const Eigen::Quaterniond q = h->orientation();
    boxes_.at(id)->set_pose(h->position() + q * params_.box_hook_offset_m, q);
  }
}

void CargoSystem::before_step(std::int64_t, double) {}

bool CargoSystem::after_step(std::int64_t, double) {
  // A failed helicopter (crash, terrain contact, loss of control) loses what it holds.
  bool event = false;
  for (const auto& [name, h] : platforms_) {
    if (!h->failed()) continue;
    if (ledger_.boxes_on(name).empty() && !ledger_.carrier_on(name)) continue;
    platform_lost(name);
    event = true;
  }
  sync_all();
  if (check_every_step_ && ledger_.version() != checked_version_) {
    std::string why;
    const bool ok = check_consistent(&why);
    TSTSIM_DEMAND_MSG(ok, why.c_str());
    checked_version_ = ledger_.version();
  }
  return event;
}

bool CargoSystem::check_consistent(std::string* why) const {
  if (!ledger_.check(why)) return false;
  auto bad = [why](std::string msg) {
    if (why != nullptr) *why = std::move(msg);
    return false;
  };
  for (const auto& [id, b] : boxes_) {
    const Location l = *ledger_.where(id);
    auto bh = box_host_.find(id);
    const bool hooked = bh != box_host_.end();
    if ((l.kind == Location::Kind::kPlatform) != hooked)
      return bad("box " + id + " is " + to_string(l) +
                 " in the ledger but hooked: " + (hooked ? "yes" : "no"));
    if (hooked && (bh->second->name() != l.holder || !bh->second->has_payload(box_keys_.at(id))))
      return bad("box " + id + " hangs on the wrong helicopter");
    if (l.kind == Location::Kind::kSlot && carrier(l.holder)->box_in(l.slot) != b.get())
      return bad("box " + id + " is not physically in " + to_string(l));
  }
  for (const auto& [cid, c] : carriers_) {
    const Location l = *ledger_.where_carrier(cid);
    const bool on_platform = l.kind == Location::Kind::kPlatform;
    if (on_platform != (c->host_ != nullptr))
      return bad("carrier " + cid + " attachment disagrees with the ledger");
    if (on_platform && (c->host_->name() != l.holder || !c->host_->has_payload(c->payload_key_)))
      return bad("carrier " + cid + " hangs on the wrong helicopter");
    for (int s = 0; s < c->slot_count(); ++s) {
      const Box* b = c->box_in(s);
      const auto in_ledger = ledger_.box_in_slot(cid, s);
      if ((b == nullptr) != !in_ledger || (b != nullptr && b->id() != *in_ledger))
        return bad("slot " + cid + "#" + std::to_string(s) + " disagrees with the ledger");
    }
  }
  return true;
}

}  // namespace tstsim::carrier
