#include "des/simulator.h"

#include <algorithm>

namespace tstsim::des {

std::string_view to_string(RunStatus s) noexcept {
  switch (s) {
    case RunStatus::kQueueEmpty:
      return "queue_empty";
    case RunStatus::kTimeReached:
      return "time_reached";
    case RunStatus::kStopped:
      return "stopped";
  }
  return "unknown";
}

struct Simulator::Timer {
  Handler handler;
  Time period;
  Time next;  // time of the pending firing
  int priority = 0;
  std::uint32_t generation = 0;
  bool active = false;
  bool running = false;  // its handler is on the stack
  EventHandle event;
};

Simulator::Simulator() = default;
Simulator::~Simulator() = default;

EventHandle Simulator::schedule_at(Time t, Handler h, int priority) {
  TSTSIM_DEMAND_MSG(t >= now_, "schedule_at: time is before now()");
  TSTSIM_DEMAND_MSG(static_cast<bool>(h), "schedule_at: empty handler");
  std::uint32_t index = 0;
  if (!free_slots_.empty()) {
    index = free_slots_.back();
    free_slots_.pop_back();
  } else {
    TSTSIM_DEMAND(slot_count_ < 0xffffffffu);
    index = slot_count_++;
    if ((index >> kChunkBits) >= chunks_.size()) {
      chunks_.push_back(std::make_unique<Slot[]>(std::size_t{1} << kChunkBits));
      // free_slot() must never allocate (cancel() is noexcept): keep room for every slot.
      free_slots_.reserve(chunks_.size() << kChunkBits);
    }
  }
  Slot& s = slot(index);
  s.seq = next_seq_++;
  s.state = SlotState::kPending;
  s.handler = std::move(h);
  heap_push({t.count_ns(), priority, index});
  ++live_;
  return {index, s.generation};
}

bool Simulator::cancel(EventHandle h) noexcept {
  if (h.slot >= slot_count_) return false;
  Slot& s = slot(h.slot);
  if (s.generation != h.generation || s.state != SlotState::kPending) return false;
  s.state = SlotState::kCancelled;
  s.handler.reset();  // release captured state now, not when the key surfaces
  --live_;
  ++garbage_;
  if (garbage_ > 1024 && garbage_ > live_) compact();
  return true;
}

bool Simulator::is_pending(EventHandle h) const noexcept {
  return h.slot < slot_count_ && slot(h.slot).generation == h.generation &&
         slot(h.slot).state == SlotState::kPending;
}

void Simulator::free_slot(std::uint32_t index) noexcept {
  Slot& s = slot(index);
  s.state = SlotState::kFree;
  ++s.generation;
  free_slots_.push_back(index);
}

void Simulator::heap_push(Key k) {
  std::size_t i = heap_.size();
  heap_.push_back(k);
  while (i > 0) {
    const std::size_t p = (i - 1) >> 2;
    if (!less(k, heap_[p])) break;
    heap_[i] = heap_[p];
    i = p;
  }
  heap_[i] = k;
}

// Removes heap_[0]: walk the hole down along smallest children to a leaf, then sift the last
// key up from there (fewer comparisons than a classic sift-down; the last key is usually large).
void Simulator::heap_pop() {
  const Key last = heap_.back();
  heap_.pop_back();
  const std::size_t n = heap_.size();
  if (n == 0) return;
  Key* h = heap_.data();
  std::size_t i = 0;
  for (;;) {
    const std::size_t c = 4 * i + 1;
    if (c + 3 < n) {
      // The four children's own children are 16 consecutive keys (four cache lines): fetch them
      // while this level is compared.
      const std::size_t gc = 4 * c + 1;
      if (gc < n) {
        const char* p = reinterpret_cast<const char*>(h + gc);
        __builtin_prefetch(p);
        __builtin_prefetch(p + 64);
        __builtin_prefetch(p + 128);
        __builtin_prefetch(p + 192);
      }
      // Branch-free minimum by time alone; any equal times fall back to the full order.
      const Key* g = h + c;
      const std::size_t a = g[1].time < g[0].time ? 1 : 0;
      const std::size_t b = g[3].time < g[2].time ? 3 : 2;
      std::size_t best = g[b].time < g[a].time ? b : a;
      if (g[0].time == g[1].time || g[2].time == g[3].time || g[a].time == g[b].time) [[unlikely]] {
        const std::size_t x = less(g[1], g[0]) ? 1 : 0;
        const std::size_t y = less(g[3], g[2]) ? 3 : 2;
        best = less(g[y], g[x]) ? y : x;
      }
      h[i] = g[best];
      i = c + best;
    } else {
      if (c < n) {
        std::size_t best = c;
        for (std::size_t j = c + 1; j < n; ++j) {
          if (less(h[j], h[best])) best = j;
        }
        h[i] = h[best];
        i = best;
      }
      break;
    }
  }
  while (i > 0) {
    const std::size_t p = (i - 1) >> 2;
    if (!less(last, h[p])) break;
    h[i] = h[p];
    i = p;
  }
  h[i] = last;
}

void Simulator::sift_down(std::size_t i) {
  const std::size_t n = heap_.size();
  const Key k = heap_[i];
  for (;;) {
    const std::size_t c = 4 * i + 1;
    if (c >= n) break;
    std::size_t best = c;
    const std::size_t end = std::min(c + 4, n);
    for (std::size_t j = c + 1; j < end; ++j) {
      if (less(heap_[j], heap_[best])) best = j;
    }
    if (!less(heap_[best], k)) break;
    heap_[i] = heap_[best];
    i = best;
  }
  heap_[i] = k;
}

void Simulator::compact() {
  std::size_t w = 0;
  for (const Key& k : heap_) {
    if (slot(k.slot).state == SlotState::kCancelled) {
      free_slot(k.slot);
    } else {
      heap_[w++] = k;
    }
  }
  heap_.shrink_to(w);
  garbage_ = 0;
  if (w > 1) {
    for (std::size_t i = (w - 2) / 4 + 1; i-- > 0;) sift_down(i);
  }
}

bool Simulator::run_next(Time bound) {
  while (!heap_.empty()) {
    const Key top = heap_.front();
    Slot& s = slot(top.slot);
    if (s.state == SlotState::kCancelled) {
      heap_pop();
      free_slot(top.slot);
      --garbage_;
      continue;
    }
    if (top.time > bound.count_ns()) return false;
    heap_pop();
    if (!heap_.empty()) {
      // The next event's slot is usually cold (scheduled long ago): start fetching it now.
      __builtin_prefetch(&slot(heap_.front().slot));
    }
    now_ = Time::ns(top.time);
    --live_;
    ++executed_;
    // Run in place (slot addresses are stable); the slot is recycled afterwards, even if the
    // handler throws.
    s.state = SlotState::kRunning;
    struct Recycle {
      Simulator* sim;
      std::uint32_t index;
      ~Recycle() {
        sim->slot(index).handler.reset();
        sim->free_slot(index);
      }
    } recycle{this, top.slot};
    s.handler();
    return true;
  }
  return false;
}

RunStatus Simulator::run() {
  stop_requested_ = false;
  while (run_next(Time::max())) {
    if (stop_requested_) {
      stop_requested_ = false;
      return RunStatus::kStopped;
    }
  }
  return RunStatus::kQueueEmpty;
}

RunStatus Simulator::run_until(Time t) {
  TSTSIM_DEMAND_MSG(t >= now_, "run_until: bound is before now()");
  stop_requested_ = false;
  while (run_next(t)) {
    if (stop_requested_) {
      stop_requested_ = false;
      return RunStatus::kStopped;
    }
  }
  now_ = t;
  return RunStatus::kTimeReached;
}

bool Simulator::step() { return run_next(Time::max()); }

Time Simulator::next_event_time() {
  while (!heap_.empty()) {
    const Key top = heap_.front();
    if (slot(top.slot).state != SlotState::kCancelled) return Time::ns(top.time);
    heap_pop();
    free_slot(top.slot);
    --garbage_;
  }
  return Time::max();
}

TimerHandle Simulator::every(Time period, Handler h, int priority) {
  TSTSIM_DEMAND_MSG(period > Time::zero(), "every: period must be > 0");
  return every_from(now_ + period, period, std::move(h), priority);
}

TimerHandle Simulator::every_from(Time first, Time period, Handler h, int priority) {
  TSTSIM_DEMAND_MSG(period > Time::zero(), "every_from: period must be > 0");
  TSTSIM_DEMAND_MSG(first >= now_, "every_from: first firing is before now()");
  TSTSIM_DEMAND_MSG(static_cast<bool>(h), "every_from: empty handler");
  std::uint32_t index = 0;
  if (!free_timers_.empty()) {
    index = free_timers_.back();
    free_timers_.pop_back();
  } else {
    index = static_cast<std::uint32_t>(timers_.size());
    timers_.push_back(std::make_unique<Timer>());
    if (free_timers_.capacity() < timers_.size()) free_timers_.reserve(timers_.capacity());
  }
  Timer& t = *timers_[index];
  t.handler = std::move(h);
  t.period = period;
  t.next = first;
  t.priority = priority;
  t.active = true;
  t.running = false;
  const std::uint32_t gen = t.generation;
  t.event = schedule_at(
      first, [this, index, gen] { fire_timer(index, gen); }, priority);
  return {index, gen};
}

void Simulator::fire_timer(std::uint32_t index, std::uint32_t generation) {
  Timer& t = *timers_[index];  // stable: timers are heap-allocated
  if (t.generation != generation || !t.active) return;
  t.running = true;
  t.event = EventHandle{};
  t.handler();
  t.running = false;
  if (!t.active) {  // cancelled by its own handler
    t.handler.reset();
    ++t.generation;
    free_timers_.push_back(index);
    return;
  }
  t.next = t.next + t.period;  // throws std::overflow_error past Time::max()
  t.event = schedule_at(
      t.next, [this, index, generation] { fire_timer(index, generation); }, t.priority);
}

bool Simulator::cancel(TimerHandle h) noexcept {
  if (h.index >= timers_.size()) return false;
  Timer& t = *timers_[h.index];
  if (t.generation != h.generation || !t.active) return false;
  t.active = false;
  cancel(t.event);
  if (!t.running) {
    t.handler.reset();
    ++t.generation;
    free_timers_.push_back(h.index);
  }
  return true;
}

bool Simulator::is_active(TimerHandle h) const noexcept {
  return h.index < timers_.size() && timers_[h.index]->generation == h.generation &&
         timers_[h.index]->active;
}

}  // namespace tstsim::des
