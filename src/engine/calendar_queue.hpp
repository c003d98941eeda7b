#pragma once
// Calendar event queue in the spirit of G. Paul, J. Comput. Phys. 221, 615 (2007): O(1) per event.
//
// Each of the n ids (one per particle: one event per particle) has a key (its event time).
// Time is cut into buckets of fixed width; only the current bucket is ordered (an array sorted on
// (key, id), so ties are broken by id and the pop order is a pure function of the keys), later
// buckets of the current "year" are unsorted intrusive doubly-linked lists, and events beyond the
// year go to an overflow list that is redistributed when the year ends. Bucket assignment is
// monotone in the key, so the pop order is exactly the order of (key, id) whatever the width.
// (An unsorted array with a cached, SIMD-scanned minimum for the current bucket was measured
// too: no faster. A binary heap, the form before the sorted array, cost ~100 instructions more
// per event: a pop sifts through every level, where the sorted array moves nothing.)
//
// CalendarCore keeps its per-id state (key, links, where) in nodes owned by the caller, so the
// engine can put them in the same cache line as the rest of a sphere's event record: one event
// then touches one line for its own bookkeeping. The current bucket's array holds (key, id)
// pairs, so ordering it reads no node. CalendarQueue is the self-contained form (nodes of its own).
#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace granshear {

// What CalendarCore needs in a node (any struct with these members will do).
struct QueueNode {
  double key;
  std::int32_t qnext, qprev;  // bucket-list links; in the current bucket, qnext is the position
  std::int32_t where;         // kAbsent, kHeap or the bucket (the overflow list: n_buckets)
};

template <class Node>
class CalendarCore {
 public:
  using Id = std::int32_t;
  static constexpr Id kNone = -1;
  // where codes: absent, in the current bucket (kHeap, the name from its heap days); >= 0: a
  // later bucket or the overflow list.
  static constexpr Id kAbsent = -3, kHeap = -2;

  // Empty queue for ids [0, n) with buckets [t0 + k w, t0 + (k + 1) w), k in [0, n_buckets).
  void reset(Node* nd, Id n, double t0, double width, Id n_buckets) {
    for (Id i = 0; i < n; ++i) {
      nd[i].key = kInf;
      nd[i].qnext = nd[i].qprev = kNone;
      nd[i].where = kAbsent;
    }
    now_.clear();
    now_.reserve(64);
    n_buckets_ = n_buckets < 1 ? 1 : n_buckets;
    head_.assign(static_cast<std::size_t>(n_buckets_) + 1, kNone);  // the last: overflow
    n_buckets_d_ = static_cast<double>(n_buckets_);
    base_ = t0;
    width_ = width > 0 && std::isfinite(width) ? width : 1.0;
    inv_width_ = 1.0 / width_;
    // Start before bucket 0, so that the first events (all of them, in a reset) go to its list
    // and are sorted once when it is loaded, not inserted one by one into the sorted array
    // (quadratic when many share a bucket, e.g. simultaneous events of an overlapping start).
    cur_ = -1;
    cur_end_ = 0.0;
    size_ = 0;
    n_ids_ = n;
    pre_ = kNone;
    pre_bucket_ = -1;
  }

  Id size() const { return size_; }
  double bucket_width() const { return width_; }
  Id bucket_count() const { return n_buckets_; }
  std::size_t bytes() const {
    return head_.capacity() * sizeof(Id) + now_.capacity() * sizeof(Entry);
  }

  // Insert id, or move it if present, with the given key.
  void set(Node* nd, Id id, double t) {
    Node& x = nd[id];
    if (x.where != kAbsent) erase(nd, id);
    x.key = t;
    ++size_;
    const double rel = (t - base_) * inv_width_;
    // Compare in floating point first: rel may be huge or infinite (the overflow list, at index
    // n_buckets, takes everything beyond the year).
    if (rel < cur_end_) {
      now_insert(nd, id, t);
    } else {
      list_push(nd, static_cast<Id>(rel < n_buckets_d_ ? rel : n_buckets_d_), id);
    }
  }

  void erase(Node* nd, Id id) {
    Node& x = nd[id];
    const Id w = x.where;
    assert(w != kAbsent);
    if (w == kHeap) {
      now_erase(nd, x.qnext);
    } else {
      list_erase(nd, w, id);
    }
    x.where = kAbsent;
    --size_;
  }

  // The id with the smallest (key, id); kNone if empty. May advance the calendar.
  Id top(Node* nd) {
    while (now_.empty()) {
      if (size_ == 0) return kNone;
      if (!advance_bucket(nd)) return kNone;
    }
    return id_of(now_.back());
  }
  // The current bucket's k-th smallest id (k = 0: the top), without advancing the calendar
  // (kNone if absent): the next events but for insertions, for prefetching.
  Id peek(std::size_t k = 0) const {
    return k < now_.size() ? id_of(now_[now_.size() - 1 - k]) : kNone;
  }
  // Walk the next bucket's list one node per call, fetching ahead, so that its nodes are in
  // cache when the bucket is loaded (otherwise a chain of dependent misses). Call
  // once per event. Only a hint: the lists may change under the walk (a node that moved sends
  // the walk elsewhere, always to a valid id), which can cost a useless fetch, never a result.
  void prewalk(const Node* nd) {
    if (pre_bucket_ != cur_ + 1) {  // the calendar moved on: start on the new next bucket
      pre_bucket_ = cur_ + 1;
      pre_ = pre_bucket_ < n_buckets_ ? head_[pre_bucket_] : kNone;
      if (pre_ != kNone) __builtin_prefetch(&nd[pre_]);
      return;
    }
    if (pre_ == kNone) return;
    const Id nx = nd[pre_].qnext;  // fetched one call ago
    if (nx >= 0 && nx < n_ids_) __builtin_prefetch(&nd[nx]);
    pre_ = nx >= 0 && nx < n_ids_ ? nx : kNone;
  }
  void pop(Node* nd) {
    const Id id = top(nd);
    assert(id != kNone);
    erase(nd, id);
  }
  // pop() right after top() returned id (!= kNone): the top is the current bucket's last entry.
  void pop_top(Node* nd, Id id) {
    assert(!now_.empty() && id_of(now_.back()) == id && nd[id].where == kHeap);
    nd[id].where = kAbsent;
    --size_;
    now_.pop_back();
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // An entry of the current bucket is (key, id) as one 128-bit unsigned integer: the key's bits
  // made monotone (negative keys flipped whole, the others their sign bit set; -0 taken as +0) in
  // the high half, the id (>= 0) in the low half. Comparing two entries is then one integer
  // comparison (no branch, no floating-point flags), the order exactly that of (key, id).
  __extension__ typedef unsigned __int128 Entry;
  static Entry entry(double key, Id id) {
    const auto b = std::bit_cast<std::uint64_t>(key + 0.0);  // -0 + 0 = +0
    const std::uint64_t flip =
        static_cast<std::uint64_t>(static_cast<std::int64_t>(b) >> 63) | (std::uint64_t{1} << 63);
    return (static_cast<Entry>(b ^ flip) << 64) | static_cast<std::uint32_t>(id);
  }
  static Id id_of(Entry e) { return static_cast<Id>(static_cast<std::uint32_t>(e)); }

  Id& head_of(Id bucket) { return head_[bucket]; }

  void list_push(Node* nd, Id bucket, Id id) {
    Id& head = head_of(bucket);
    Node& x = nd[id];
    x.where = bucket;
    x.qprev = kNone;
    x.qnext = head;
    if (head != kNone) nd[head].qprev = id;
    head = id;
  }
  void list_erase(Node* nd, Id bucket, Id id) {
    const Node& x = nd[id];
    if (x.qprev != kNone) {
      nd[x.qprev].qnext = x.qnext;
    } else {
      head_of(bucket) = x.qnext;
    }
    if (x.qnext != kNone) nd[x.qnext].qprev = x.qprev;
  }

  // Move to the next bucket (loading it into now_); at the end of the year, start a new one
  // at the earliest overflow event. Returns false only when every remaining key is infinite.
  bool advance_bucket(Node* nd) {
    if (cur_ + 1 < n_buckets_) {
      ++cur_;
      cur_end_ = static_cast<double>(cur_ + 1);
      Id id = head_[cur_];
      head_[cur_] = kNone;
      while (id != kNone) {
        const Id nx = nd[id].qnext;
        if (nx != kNone) __builtin_prefetch(&nd[nx]);
        nd[id].where = kHeap;
        now_.push_back(entry(nd[id].key, id));
        id = nx;
      }
      now_sort(nd);
      return true;
    }
    // New year: everything left is in the overflow list.
    double tmin = kInf;
    Id& overflow = head_[n_buckets_];
    for (Id id = overflow; id != kNone; id = nd[id].qnext)
      tmin = nd[id].key < tmin ? nd[id].key : tmin;
    if (!(tmin < kInf)) return false;
    const double year = width_ * n_buckets_;
    const double next_base = base_ + year;
    base_ = tmin < next_base + year ? next_base : tmin;  // skip empty years
    cur_ = -1;
    cur_end_ = 0.0;
    pre_bucket_ = -1;
    Id id = overflow;
    overflow = kNone;
    while (id != kNone) {
      const Id nx = nd[id].qnext;
      const double rel = (nd[id].key - base_) * inv_width_;
      if (rel < static_cast<double>(n_buckets_)) {
        list_push(nd, rel < 0 ? 0 : static_cast<Id>(rel), id);
      } else {
        list_push(nd, n_buckets_, id);
      }
      id = nx;
    }
    return true;
  }

  // The current bucket is now_, sorted in decreasing order: the next event is at the back, so a
  // pop moves nothing; a node's qnext is its position. Inserting or erasing inside the bucket
  // (rare: most new events land in later buckets) moves the nearer entries by one.
  void now_insert(Node* nd, Id id, double key) {
    nd[id].where = kHeap;
    const Entry e = entry(key, id);
    now_.push_back(e);
    Id pos = static_cast<Id>(now_.size()) - 1;
    while (pos > 0 && now_[pos - 1] < e) {
      now_[pos] = now_[pos - 1];
      nd[id_of(now_[pos])].qnext = pos;
      --pos;
    }
    now_[pos] = e;
    nd[id].qnext = pos;
  }
  void now_erase(Node* nd, Id pos) {
    // Unsigned indices: with signed ones GCC 12 cannot see that k + 1 stays inside the array
    // and warns of an overflowing memmove (-Wstringop-overflow) where it inlines this.
    const std::size_t last = now_.size() - 1;
    for (auto k = static_cast<std::size_t>(pos); k < last; ++k) {
      now_[k] = now_[k + 1];
      nd[id_of(now_[k])].qnext = static_cast<Id>(k);
    }
    now_.pop_back();
  }
  // The entries of a newly loaded bucket (in list order) into decreasing order, then every
  // node told its position. Insertion sort for the usual ~events_per_bucket entries.
  void now_sort(Node* nd) {
    const Id n = static_cast<Id>(now_.size());
    if (n <= 48) {
      for (Id k = 1; k < n; ++k) {
        const Entry e = now_[k];
        Id m = k;
        for (; m > 0 && now_[m - 1] < e; --m) now_[m] = now_[m - 1];
        now_[m] = e;
      }
    } else {
      std::sort(now_.begin(), now_.end(), [](Entry x, Entry y) { return y < x; });
    }
    for (Id k = 0; k < n; ++k) nd[id_of(now_[k])].qnext = k;
  }

  std::vector<Entry> now_;  // the current bucket, in decreasing order
  std::vector<Id> head_;
  double cur_end_ = 1, n_buckets_d_ = 1;  // cur_ + 1 and n_buckets_, as doubles
  double base_ = 0, width_ = 1, inv_width_ = 1;
  Id n_buckets_ = 1, cur_ = 0, size_ = 0;
  Id n_ids_ = 0, pre_ = kNone, pre_bucket_ = -1;  // prewalk() state
};

// The self-contained queue: ids [0, n) with nodes of its own.
class CalendarQueue {
 public:
  using Id = std::int32_t;
  static constexpr Id kNone = -1;

  void reset(Id n, double t0, double width, Id n_buckets) {
    nodes_.assign(static_cast<std::size_t>(n), QueueNode{});
    core_.reset(nodes_.data(), n, t0, width, n_buckets);
  }
  Id size() const { return core_.size(); }
  bool contains(Id id) const { return nodes_[id].where != Core::kAbsent; }
  double key(Id id) const { return nodes_[id].key; }
  double bucket_width() const { return core_.bucket_width(); }
  Id bucket_count() const { return core_.bucket_count(); }
  std::size_t bytes_per_id() const { return sizeof(QueueNode); }
  void set(Id id, double t) { core_.set(nodes_.data(), id, t); }
  void erase(Id id) { core_.erase(nodes_.data(), id); }
  Id top() { return core_.top(nodes_.data()); }
  double top_key() {
    const Id id = top();
    return id == kNone ? std::numeric_limits<double>::infinity() : nodes_[id].key;
  }
  void pop() { core_.pop(nodes_.data()); }

 private:
  using Core = CalendarCore<QueueNode>;
  std::vector<QueueNode> nodes_;
  Core core_;
};

}  // namespace granshear
