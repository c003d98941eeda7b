#pragma once
// The best-pair tracker of one sphere: its best and second-best collision candidates, each a
// time, a partner and the partner's collision counter when predicted, kept ordered by
// (time, partner id) as candidates are offered.
// Times are >= 0 (local clocks start at 0 at every rebase), so their IEEE bit patterns order
// like the times themselves and the updates are integer selects, without branches (in a dense
// fluid half the candidates are finite and the order of arrival is a coin toss).
#include <bit>
#include <cstdint>

#include "engine/event_record.hpp"

namespace granshear {

struct BestCandidates {
  static constexpr std::uint64_t kInfBits = 0x7ff0000000000000ull;  // bits of kNever (+inf)

  std::uint64_t best_time = kInfBits, second_time = kInfBits;  // bit patterns of the times
  std::int32_t best_partner = -1;
  std::int32_t second_partner = -1;  // EventSlot::kUnknown: the second best is not known
  std::uint32_t best_count = 0, second_count = 0;  // the partners' collision counters

  static std::uint64_t bits(double t) { return std::bit_cast<std::uint64_t>(t); }
  static double time(std::uint64_t b) { return std::bit_cast<double>(b); }

  // Ties go to the smaller id so the choice does not depend on the order of the cell lists;
  // offering kNever changes nothing.
  void offer(double t, std::int32_t j, std::uint32_t c) {
    const std::uint64_t tb = bits(t);
    const bool finite = tb < kInfBits;
    const bool beats_best = tb < best_time || (tb == best_time && finite && j < best_partner);
    const bool known_second = second_partner != EventSlot::kUnknown;
    const bool beats_second =
        known_second && (tb < second_time || (tb == second_time && finite && j < second_partner));
    // New second: the old best if t beats it, else t if it beats the second.
    const std::uint64_t new_second_time =
        beats_best ? best_time : (beats_second ? tb : second_time);
    const std::int32_t new_second_partner =
        beats_best ? best_partner : (beats_second ? j : second_partner);
    const std::uint32_t new_second_count =
        beats_best ? best_count : (beats_second ? c : second_count);
    best_time = beats_best ? tb : best_time;
    best_partner = beats_best ? j : best_partner;
    best_count = beats_best ? c : best_count;
    second_time = new_second_time;
    second_partner = new_second_partner;
    second_count = new_second_count;
  }

  // The candidates held in an event record, and back.
  static BestCandidates of(const EventNode& e) {
    return {bits(e.t_coll), bits(e.t_coll2), e.partner,
            e.partner2,     e.partner_count, e.partner_count2};
  }
  void store(EventNode& e) const {
    e.t_coll = time(best_time);
    e.partner = best_partner;
    e.partner_count = best_count;
    e.t_coll2 = time(second_time);
    e.partner2 = second_partner;
    e.partner_count2 = second_count;
  }
};

}  // namespace granshear
