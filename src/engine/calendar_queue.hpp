#pragma once
// Calendar event queue in the spirit of G. Paul, J. Comput. Phys. 221, 615 (2007): O(1) per event.
//
// Each of the n ids (one per particle: one event per particle) has a key (its event time).
// Time is cut into buckets of fixed width; only the current bucket is ordered (a binary heap on
// (key, id), so ties are broken by id and the pop order is a pure function of the keys), later
// buckets of the current "year" are unsorted intrusive doubly-linked lists, and events beyond the
// year go to an overflow list that is redistributed when the year ends. Bucket assignment is
// monotone in the key, so the pop order is exactly the order of (key, id) whatever the width.
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace granshear {

class CalendarQueue {
 public:
  using Id = std::int32_t;
  static constexpr Id kNone = -1;

  // Empty queue for ids [0, n) with buckets [t0 + k w, t0 + (k + 1) w), k in [0, n_buckets).
  void reset(Id n, double t0, double width, Id n_buckets) {
    key_.assign(n, kInf);
    next_.assign(n, kNone);
    prev_.assign(n, kNone);
    where_.assign(n, kAbsent);
    heap_pos_.assign(n, kNone);
    heap_.clear();
    heap_.reserve(64);
    n_buckets_ = n_buckets < 1 ? 1 : n_buckets;
    head_.assign(n_buckets_, kNone);
    overflow_ = kNone;
    base_ = t0;
    width_ = width > 0 && std::isfinite(width) ? width : 1.0;
    inv_width_ = 1.0 / width_;
    cur_ = 0;
    size_ = 0;
  }

  Id size() const { return size_; }
  bool contains(Id id) const { return where_[id] != kAbsent; }
  double key(Id id) const { return key_[id]; }
  double bucket_width() const { return width_; }
  Id bucket_count() const { return n_buckets_; }
  std::size_t bytes_per_id() const { return sizeof(double) + 4 * sizeof(Id); }

  // Insert id, or move it if present, with the given key.
  void set(Id id, double t) {
    if (where_[id] != kAbsent) erase(id);
    key_[id] = t;
    ++size_;
    const double rel = (t - base_) * inv_width_;
    // Compare in floating point first: rel may be huge or infinite.
    if (rel < static_cast<double>(cur_ + 1)) {
      heap_push(id);
    } else if (rel < static_cast<double>(n_buckets_)) {
      list_push(static_cast<Id>(rel), id);
    } else {
      list_push(kOverflow, id);
    }
  }

  void erase(Id id) {
    const Id w = where_[id];
    assert(w != kAbsent);
    if (w == kHeap) {
      heap_erase(id);
    } else {
      list_erase(w, id);
    }
    where_[id] = kAbsent;
    --size_;
  }

  // The id with the smallest (key, id); kNone if empty. May advance the calendar.
  Id top() {
    while (heap_.empty()) {
      if (size_ == 0) return kNone;
      if (!advance_bucket()) return kNone;
    }
    return heap_[0];
  }
  double top_key() {
    const Id id = top();
    return id == kNone ? kInf : key_[id];
  }
  void pop() {
    const Id id = top();
    assert(id != kNone);
    erase(id);
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr Id kAbsent = -3, kHeap = -2, kOverflow = -1;  // where_ codes; >= 0: bucket

  bool less(Id a, Id b) const {
    return key_[a] < key_[b] || (key_[a] == key_[b] && a < b);
  }

  void list_push(Id bucket, Id id) {
    Id& head = bucket == kOverflow ? overflow_ : head_[bucket];
    where_[id] = bucket;
    prev_[id] = kNone;
    next_[id] = head;
    if (head != kNone) prev_[head] = id;
    head = id;
  }
  void list_erase(Id bucket, Id id) {
    Id& head = bucket == kOverflow ? overflow_ : head_[bucket];
    if (prev_[id] != kNone) {
      next_[prev_[id]] = next_[id];
    } else {
      head = next_[id];
    }
    if (next_[id] != kNone) prev_[next_[id]] = prev_[id];
  }

  // Move to the next bucket (loading it into the heap); at the end of the year, start a new one
  // at the earliest overflow event. Returns false only when every remaining key is infinite.
  bool advance_bucket() {
    if (cur_ + 1 < n_buckets_) {
      ++cur_;
      Id id = head_[cur_];
      head_[cur_] = kNone;
      while (id != kNone) {
        const Id nx = next_[id];
        heap_push(id);
        id = nx;
      }
      return true;
    }
    // New year: everything left is in the overflow list.
    double tmin = kInf;
    for (Id id = overflow_; id != kNone; id = next_[id]) tmin = key_[id] < tmin ? key_[id] : tmin;
    if (!(tmin < kInf)) return false;
    const double year = width_ * n_buckets_;
    const double next_base = base_ + year;
    base_ = tmin < next_base + year ? next_base : tmin;  // skip empty years
    cur_ = -1;
    Id id = overflow_;
    overflow_ = kNone;
    while (id != kNone) {
      const Id nx = next_[id];
      const double rel = (key_[id] - base_) * inv_width_;
      if (rel < static_cast<double>(n_buckets_)) {
        list_push(rel < 0 ? 0 : static_cast<Id>(rel), id);
      } else {
        list_push(kOverflow, id);
      }
      id = nx;
    }
    return true;
  }

  void heap_push(Id id) {
    where_[id] = kHeap;
    heap_.push_back(id);
    sift_up(static_cast<Id>(heap_.size()) - 1);
  }
  void heap_erase(Id id) {
    const Id pos = heap_pos_[id];
    const Id last = heap_.back();
    heap_.pop_back();
    heap_pos_[id] = kNone;
    if (last == id) return;
    heap_[pos] = last;
    heap_pos_[last] = pos;
    if (pos > 0 && less(last, heap_[(pos - 1) / 2])) {
      sift_up(pos);
    } else {
      sift_down(pos);
    }
  }
  void sift_up(Id pos) {
    const Id id = heap_[pos];
    while (pos > 0) {
      const Id parent = (pos - 1) / 2;
      if (!less(id, heap_[parent])) break;
      heap_[pos] = heap_[parent];
      heap_pos_[heap_[pos]] = pos;
      pos = parent;
    }
    heap_[pos] = id;
    heap_pos_[id] = pos;
  }
  void sift_down(Id pos) {
    const Id n = static_cast<Id>(heap_.size());
    const Id id = heap_[pos];
    for (;;) {
      Id child = 2 * pos + 1;
      if (child >= n) break;
      if (child + 1 < n && less(heap_[child + 1], heap_[child])) ++child;
      if (!less(heap_[child], id)) break;
      heap_[pos] = heap_[child];
      heap_pos_[heap_[pos]] = pos;
      pos = child;
    }
    heap_[pos] = id;
    heap_pos_[id] = pos;
  }

  std::vector<double> key_;
  std::vector<Id> next_, prev_, where_, heap_pos_;
  std::vector<Id> heap_;
  std::vector<Id> head_;
  Id overflow_ = kNone;
  double base_ = 0, width_ = 1, inv_width_ = 1;
  Id n_buckets_ = 1, cur_ = 0, size_ = 0;
};

}  // namespace granshear
