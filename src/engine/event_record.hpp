#pragma once
// The per-sphere event record, in two forms: EventSlot, what a checkpoint stores (engine image),
// and EventNode, the engine's own, with the calendar-queue links in the same cache line.
#include <cstdint>

#include "engine/pair_prediction.hpp"

namespace granshear {

// The per-sphere event record: the best and second-best collision candidates and the cell exit.
struct EventSlot {
  static constexpr std::int32_t kUnknown = -2;  // partner2: second-best not known
  double t_coll = kNever;                       // best candidate collision time (local clock)
  double t_cross = kNever;                      // cell exit time
  double t_coll2 = kNever;                      // second-best candidate
  std::int32_t partner = -1;                    // -1: no candidate
  std::uint32_t partner_count = 0;              // partner's collision counter when predicted
  std::int32_t partner2 = kUnknown;             // -1: no second candidate; kUnknown: not known
  std::uint32_t partner_count2 = 0;
  std::int32_t face = 0;  // exit face: 2 * axis + (side > 0)
  std::int32_t pad = 0;
};
static_assert(sizeof(EventSlot) == 48);

// The engine's own per-sphere event record: the EventSlot fields plus the calendar-queue node,
// in one cache line (an event touches one line for its own bookkeeping).
struct alignas(64) EventNode {
  double t_coll = kNever, t_cross = kNever, t_coll2 = kNever;
  double key = kNever;  // queue key
  std::int32_t partner = -1;
  std::uint32_t partner_count = 0;
  std::int32_t partner2 = EventSlot::kUnknown;
  std::uint32_t partner_count2 = 0;
  std::int32_t qnext = -1, qprev = -1, where = -3;  // queue links (see calendar_queue.hpp)
  std::int32_t face = 0;
};
static_assert(sizeof(EventNode) == 64);

// The record without (to_node: with fresh) queue links.
inline EventNode to_node(const EventSlot& s) {
  EventNode e;
  e.t_coll = s.t_coll;
  e.t_cross = s.t_cross;
  e.t_coll2 = s.t_coll2;
  e.partner = s.partner;
  e.partner_count = s.partner_count;
  e.partner2 = s.partner2;
  e.partner_count2 = s.partner_count2;
  e.face = s.face;
  return e;
}
inline EventSlot to_slot(const EventNode& e) {
  EventSlot s;
  s.t_coll = e.t_coll;
  s.t_cross = e.t_cross;
  s.t_coll2 = e.t_coll2;
  s.partner = e.partner;
  s.partner_count = e.partner_count;
  s.partner2 = e.partner2;
  s.partner_count2 = e.partner_count2;
  s.face = e.face;
  return s;
}

}  // namespace granshear
