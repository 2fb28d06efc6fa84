#include "ltp/sim/can/virtual_bus.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace ltp::sim::can {
namespace {

constexpr uint32_t kErrorPassiveLimit = 128;  // TEC or REC at or above: error-passive
constexpr uint32_t kBusOffLimit = 256;        // TEC at or above: bus-off
constexpr uint32_t kTecPerError = 8;
constexpr uint32_t kIntermissionBits = 3;

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("virtual bus: " + what);
}

bool delivery_later(const auto& a, const auto& b) {
  return a.time_ns != b.time_ns ? a.time_ns > b.time_ns : a.seq > b.seq;
}

// Descending (key, seq): the next frame to send is at the back.
bool tx_before(const auto& a, const auto& b) {
  return a.key != b.key ? a.key > b.key : a.seq > b.seq;
}

}  // namespace

std::string_view to_string(SendStatus status) {
  switch (status) {
    case SendStatus::queued:
      return "queued";
    case SendStatus::unknown_node:
      return "unknown node";
    case SendStatus::malformed_frame:
      return "malformed frame";
    case SendStatus::queue_full:
      return "transmit queue full";
    case SendStatus::bus_off:
      return "node is bus-off";
    case SendStatus::in_the_past:
      return "time before now";
  }
  return "?";
}

std::string_view to_string(ErrorState state) {
  switch (state) {
    case ErrorState::error_active:
      return "error-active";
    case ErrorState::error_passive:
      return "error-passive";
    case ErrorState::bus_off:
      return "bus-off";
  }
  return "?";
}

VirtualBus::VirtualBus(BusSettings settings) : settings_(settings), rng_state_(settings.seed) {
  if (settings_.nominal_bit_s == 0) bad("settings.nominal_bit_s: must be > 0");
  if (settings_.data_bit_s == 0) bad("settings.data_bit_s: must be > 0");
  if (settings_.data_bit_s < settings_.nominal_bit_s) {
    bad("settings.data_bit_s: " + std::to_string(settings_.data_bit_s) +
        " is below nominal_bit_s " + std::to_string(settings_.nominal_bit_s));
  }
  if (settings_.tx_queue_capacity == 0) bad("settings.tx_queue_capacity: must be > 0");
  if (settings_.rx_queue_capacity == 0) bad("settings.rx_queue_capacity: must be > 0");
  sequence_ns_ = bits_ns(kRecoverySequenceBits);
  error_frame_ns_ = bits_ns(kErrorFrameBits);
  suspend_ns_ = bits_ns(kSuspendTransmissionBits);
  nodes_.reserve(kMaxNodes);
  deliveries_.reserve(4 * kMaxNodes);
  records_.reserve(64);
  free_records_.reserve(64);
}

NodeId VirtualBus::attach(std::string name, NodeSettings settings) {
  if (name.empty()) bad("attach: empty node name");
  if (nodes_.size() >= kMaxNodes)
    bad("attach '" + name + "': more than " + std::to_string(kMaxNodes) + " nodes");
  for (const Node& n : nodes_) {
    if (n.name == name) bad("attach '" + name + "': name already attached");
  }
  const std::size_t tx_cap = settings.tx_queue_capacity.value_or(settings_.tx_queue_capacity);
  const std::size_t rx_cap = settings.rx_queue_capacity.value_or(settings_.rx_queue_capacity);
  if (tx_cap == 0) bad("attach '" + name + "': tx_queue_capacity must be > 0");
  if (rx_cap == 0) bad("attach '" + name + "': rx_queue_capacity must be > 0");
  Node node;
  node.name = std::move(name);
  node.rx_latency_ns = settings.rx_latency_ns.value_or(settings_.rx_latency_ns);
  node.tx_capacity = tx_cap;
  node.filters = std::move(settings.rx_filters);
  node.receive_own = settings.receive_own_frames;
  node.fifo = settings.tx_order == TxOrder::fifo;
  node.tx.reserve(tx_cap);
  node.scheduled.reserve(tx_cap);
  node.rx.resize(rx_cap);
  nodes_.push_back(std::move(node));
  // Enough delivery slots for every node to have a few frames on their way without growing.
  if (deliveries_.capacity() < 4 * nodes_.size() * nodes_.size())
    deliveries_.reserve(4 * nodes_.size() * nodes_.size());
  return static_cast<NodeId>(nodes_.size() - 1);
}

VirtualBus::Node& VirtualBus::node_at(NodeId node) {
  if (node >= nodes_.size())
    throw std::out_of_range("virtual bus: node " + std::to_string(node) + " is not attached");
  return nodes_[node];
}
const VirtualBus::Node& VirtualBus::node_at(NodeId node) const {
  if (node >= nodes_.size())
    throw std::out_of_range("virtual bus: node " + std::to_string(node) + " is not attached");
  return nodes_[node];
}

const std::string& VirtualBus::node_name(NodeId node) const {
  return node_at(node).name;
}

void VirtualBus::set_rx_filters(NodeId node, std::vector<RxFilter> filters) {
  node_at(node).filters = std::move(filters);
}

bool VirtualBus::accepts(const Node& node, const CanFrame& frame) {
  if (node.filters.empty()) return true;
  for (const RxFilter& f : node.filters) {
    if (f.extended && *f.extended != frame.extended) continue;
    if ((frame.id & f.mask) == (f.id & f.mask)) return true;
  }
  return false;
}
const NodeStatistics& VirtualBus::node_statistics(NodeId node) const {
  return node_at(node).stats;
}
std::size_t VirtualBus::rx_pending(NodeId node) const {
  return node_at(node).rx_count;
}
std::size_t VirtualBus::tx_pending(NodeId node) const {
  const Node& n = node_at(node);
  return n.tx.size() + n.scheduled.size();
}
uint32_t VirtualBus::transmit_error_count(NodeId node) const {
  return node_at(node).tec;
}
uint32_t VirtualBus::receive_error_count(NodeId node) const {
  return node_at(node).rec;
}

ErrorState VirtualBus::error_state(NodeId node) const {
  const Node& n = node_at(node);
  if (n.bus_off) return ErrorState::bus_off;
  if (n.tec >= kErrorPassiveLimit || n.rec >= kErrorPassiveLimit) return ErrorState::error_passive;
  return ErrorState::error_active;
}

uint32_t VirtualBus::arbitration_key(const CanFrame& frame) {
  // Bits in the order they are sent: base id (11), then for a standard data frame RTR = 0 and
  // IDE = 0; for an extended frame SRR = 1, IDE = 1 and the 18-bit extension. RTR/RRS of the
  // extended frame is dominant for data frames and adds nothing to the order.
  if (!frame.extended) return (frame.id & protocol::kMaxStandardId) << 20;
  const uint32_t base = (frame.id >> 18) & protocol::kMaxStandardId;
  return (base << 20) | (1u << 19) | (1u << 18) | (frame.id & 0x3FFFFu);
}

uint64_t VirtualBus::bits_ns(uint32_t nominal_bits) const {
  return protocol::frame_duration_ns(
      protocol::FrameBits{nominal_bits, 0},
      protocol::BitRates{settings_.nominal_bit_s, settings_.data_bit_s});
}

uint64_t VirtualBus::frame_time_ns(const CanFrame& frame) const {
  const protocol::FrameBits bits = settings_.stuffing == Stuffing::exact
                                       ? protocol::exact_frame_bits(frame)
                                       : protocol::worst_case_frame_bits(frame);
  return protocol::frame_duration_ns(
      bits, protocol::BitRates{settings_.nominal_bit_s, settings_.data_bit_s});
}

SendStatus VirtualBus::send(NodeId node, const CanFrame& frame) {
  return send_at(node, frame, now_ns_);
}

SendStatus VirtualBus::send_at(NodeId node, const CanFrame& frame, uint64_t t_ns) {
  if (node >= nodes_.size()) return SendStatus::unknown_node;
  Node& n = nodes_[node];
  SendStatus status = SendStatus::queued;
  if (t_ns < now_ns_) {
    status = SendStatus::in_the_past;
  } else if (!protocol::is_well_formed(frame) || (frame.fd && !settings_.fd)) {
    status = SendStatus::malformed_frame;
  } else if (n.bus_off) {
    status = SendStatus::bus_off;
  } else if (n.tx.size() + n.scheduled.size() >= n.tx_capacity) {
    status = SendStatus::queue_full;
  }
  if (status != SendStatus::queued) {
    ++n.stats.send_rejected;
    return status;
  }
  TxEntry entry;
  entry.frame = frame;
  entry.bits = settings_.stuffing == Stuffing::exact ? protocol::exact_frame_bits(frame)
                                                     : protocol::worst_case_frame_bits(frame);
  entry.enqueue_ns = t_ns;
  entry.seq = send_seq_++;
  entry.key = arbitration_key(frame);
  if (t_ns == now_ns_) {
    insert_tx(n, entry);
  } else {
    // Latest first, so the next one due is at the back; equal times keep their call order.
    const auto pos = std::upper_bound(
        n.scheduled.begin(), n.scheduled.end(), entry, [](const TxEntry& a, const TxEntry& b) {
          return a.enqueue_ns != b.enqueue_ns ? a.enqueue_ns > b.enqueue_ns : a.seq > b.seq;
        });
    n.scheduled.insert(pos, entry);
  }
  return SendStatus::queued;
}

void VirtualBus::insert_tx(Node& n, const TxEntry& entry) {
  if (n.fifo) {
    // Oldest at the back. Frames arrive in time order with rising seq, so the newest goes to
    // the front, except a send() made after a send_at() that became due at the same time.
    const auto pos =
        std::upper_bound(n.tx.begin(), n.tx.end(), entry, [](const TxEntry& a, const TxEntry& b) {
          return a.enqueue_ns != b.enqueue_ns ? a.enqueue_ns > b.enqueue_ns : a.seq > b.seq;
        });
    n.tx.insert(pos, entry);
    return;
  }
  const auto pos =
      std::upper_bound(n.tx.begin(), n.tx.end(), entry,
                       [](const TxEntry& a, const TxEntry& b) { return tx_before(a, b); });
  n.tx.insert(pos, entry);
}

uint64_t VirtualBus::next_release_ns(NodeId& which) const {
  uint64_t earliest = kNever;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    if (!n.scheduled.empty() && n.scheduled.back().enqueue_ns < earliest) {
      earliest = n.scheduled.back().enqueue_ns;
      which = static_cast<NodeId>(i);
    }
  }
  return earliest;
}

bool VirtualBus::receive(NodeId node, RxFrame& out) {
  Node& n = node_at(node);
  if (n.rx_count == 0) return false;
  out = n.rx[n.rx_head];
  n.rx_head = (n.rx_head + 1) % n.rx.size();
  --n.rx_count;
  return true;
}

// When the next transmission would start if nothing else happened first, or kNever.
uint64_t VirtualBus::pending_start_ns() const {
  if (in_flight_) return kNever;
  uint64_t earliest = kNever;
  for (const Node& n : nodes_) {
    if (n.bus_off || n.tx.empty()) continue;
    // The head was queued last of any frame it overtook: all sends happen at now, and a
    // transmission that could have started earlier was started when time moved past it.
    earliest = std::min(earliest, std::max(n.tx.back().enqueue_ns, n.not_before_ns));
  }
  return earliest == kNever ? kNever : std::max(earliest, bus_free_ns_);
}

uint64_t VirtualBus::next_recovery_ns(NodeId& which) const {
  if (bus_off_nodes_ == 0 || in_flight_ || !settings_.auto_bus_off_recovery) return kNever;
  uint64_t earliest = kNever;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    if (!n.bus_off) continue;
    const uint64_t from = std::max(gap_start_ns_, n.bus_off_since_ns);
    const uint64_t t = from + uint64_t{kRecoverySequences - n.recovery_sequences} * sequence_ns_;
    if (t < earliest) {
      earliest = t;
      which = static_cast<NodeId>(i);
    }
  }
  return earliest;
}

uint64_t VirtualBus::next_event_ns() const {
  uint64_t t = pending_start_ns();
  if (in_flight_) t = std::min(t, in_flight_->corrupt ? in_flight_->error_ns : in_flight_->eof_ns);
  if (!deliveries_.empty()) t = std::min(t, deliveries_.front().time_ns);
  NodeId which = 0;
  t = std::min(t, next_recovery_ns(which));
  t = std::min(t, next_release_ns(which));
  return t;
}

void VirtualBus::advance_to(uint64_t t_ns) {
  if (t_ns < now_ns_) {
    bad("advance_to(" + std::to_string(t_ns) + " ns): before now (" + std::to_string(now_ns_) +
        " ns)");
  }
  for (;;) {
    // Candidate events, in the order they are taken on equal times.
    const uint64_t completion =
        in_flight_ ? (in_flight_->corrupt ? in_flight_->error_ns : in_flight_->eof_ns) : kNever;
    const uint64_t delivery = deliveries_.empty() ? kNever : deliveries_.front().time_ns;
    NodeId recovering = 0;
    const uint64_t recovery = next_recovery_ns(recovering);
    NodeId releasing = 0;
    const uint64_t release = next_release_ns(releasing);
    const uint64_t start = pending_start_ns();
    const uint64_t first = std::min({completion, delivery, recovery, release});
    if (first <= t_ns && first <= start) {
      now_ns_ = std::max(now_ns_, first);
      if (release == first) {
        // A send_at frame becomes due: it joins the queue before an arbitration at this time.
        Node& n = nodes_[releasing];
        insert_tx(n, n.scheduled.back());
        n.scheduled.pop_back();
      } else if (completion == first) {
        complete_transmission();
      } else if (delivery == first) {
        std::pop_heap(deliveries_.begin(), deliveries_.end(),
                      [](const Delivery& a, const Delivery& b) { return delivery_later(a, b); });
        const Delivery d = deliveries_.back();
        deliveries_.pop_back();
        deliver(d);
      } else {
        leave_bus_off(recovering, first);
      }
      continue;
    }
    if (start < t_ns) {
      now_ns_ = std::max(now_ns_, start);
      start_transmission(start);
      continue;
    }
    break;
  }
  now_ns_ = t_ns;
  stats_.window_end_ns = t_ns;
}

void VirtualBus::count_recovery_until(uint64_t t_ns) {
  if (bus_off_nodes_ == 0 || !settings_.auto_bus_off_recovery) return;
  for (Node& n : nodes_) {
    if (!n.bus_off) continue;
    const uint64_t from = std::max(gap_start_ns_, n.bus_off_since_ns);
    if (t_ns <= from) continue;
    const uint64_t seen = (t_ns - from) / sequence_ns_;
    n.recovery_sequences =
        static_cast<uint32_t>(std::min<uint64_t>(kRecoverySequences, n.recovery_sequences + seen));
  }
}

void VirtualBus::start_transmission(uint64_t start_ns) {
  // Arbitration among the nodes ready at start_ns.
  std::size_t winner = nodes_.size();
  uint32_t best_key = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    if (n.bus_off || n.tx.empty() || n.not_before_ns > start_ns) continue;
    const TxEntry& head = n.tx.back();
    if (head.enqueue_ns > start_ns) continue;
    if (winner == nodes_.size() || head.key < best_key) {
      winner = i;
      best_key = head.key;
    } else if (head.key == best_key) {
      ++stats_
            // real CAN: both would win and then collide; here the lower node id wins
            .arbitration_ties;
    }
  }
  if (winner == nodes_.size())
    throw std::logic_error("virtual bus: no node ready at a pending start");
  count_recovery_until(start_ns);

  Node& sender = nodes_[winner];
  const TxEntry& entry = sender.tx.back();
  InFlight& flight = in_flight_.emplace();
  flight.sender = static_cast<NodeId>(winner);
  flight.seq = entry.seq;
  flight.start_ns = start_ns;
  flight.error_passive = error_state(flight.sender) == ErrorState::error_passive;
  apply_fault_rules(entry, flight);
  const protocol::BitRates rates{settings_.nominal_bit_s, settings_.data_bit_s};
  const protocol::FrameBits bits = entry.bits;
  if (flight.corrupt) {
    // Up to and including the ACK delimiter, then the error frame.
    flight.error_ns =
        start_ns +
        protocol::frame_duration_ns({bits.nominal_bits - kTailAfterAckBits, bits.data_bits}, rates);
    flight.end_ns = flight.error_ns + error_frame_ns_;
  } else {
    flight.eof_ns = start_ns + protocol::frame_duration_ns(
                                   {bits.nominal_bits - kIntermissionBits, bits.data_bits}, rates);
    flight.end_ns = start_ns + protocol::frame_duration_ns(bits, rates);
  }
}

bool VirtualBus::rule_matches(const FaultRule& rule, const TxEntry& entry, NodeId sender) const {
  if (rule.sender && *rule.sender != sender) return false;
  if (rule.extended && *rule.extended != entry.frame.extended) return false;
  if (rule.id && (entry.frame.id & rule.id_mask) != (*rule.id & rule.id_mask)) return false;
  return true;
}

double VirtualBus::next_uniform() {
  // splitmix64: the same sequence on every platform and standard library.
  uint64_t z = (rng_state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

void VirtualBus::apply_fault_rules(const TxEntry& entry, InFlight& flight) {
  for (Rule& r : rules_) {
    const FaultRule& rule = r.rule;
    if (!rule_matches(rule, entry, flight.sender)) continue;
    ++r.counters.matches;
    if (rule.nth != 0 && r.counters.matches != rule.nth) continue;
    if (r.counters.fires >= rule.max_fires) continue;
    if (rule.probability <= 0.0) continue;
    if (rule.probability < 1.0 && next_uniform() >= rule.probability) continue;
    ++r.counters.fires;
    switch (rule.action) {
      case FaultAction::corrupt:
        flight.corrupt = true;
        break;
      case FaultAction::drop:
        flight.drop_mask |= rule.receiver ? (uint64_t{1} << *rule.receiver) : ~uint64_t{0};
        break;
      case FaultAction::delay:
        if (rule.receiver) {
          flight.receiver_delay_ns[*rule.receiver] += rule.delay_ns;
          flight.has_receiver_delay = true;
        } else {
          flight.delay_ns += rule.delay_ns;
        }
        break;
    }
  }
}

uint32_t VirtualBus::allocate_record() {
  if (!free_records_.empty()) {
    const uint32_t index = free_records_.back();
    free_records_.pop_back();
    return index;
  }
  records_.emplace_back();
  if (free_records_.capacity() < records_.size()) free_records_.reserve(records_.capacity());
  return static_cast<uint32_t>(records_.size() - 1);
}

void VirtualBus::complete_transmission() {
  const InFlight& flight = *in_flight_;
  struct ClearOnExit {
    std::optional<InFlight>& slot;
    ~ClearOnExit() { slot.reset(); }
  } clear_on_exit{in_flight_};
  bus_free_ns_ = flight.end_ns;
  gap_start_ns_ = flight.end_ns - sequence_ns_;
  stats_.busy_ns += flight.end_ns - flight.start_ns;
  Node& sender = nodes_[flight.sender];

  if (flight.corrupt) {
    ++stats_.error_frames;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (i != flight.sender && !nodes_[i].bus_off) ++nodes_[i].rec;
    }
    BusEvent event;
    event.kind = BusEventKind::error_frame;
    event.node = flight.sender;
    event.start_ns = flight.start_ns;
    event.time_ns = flight.error_ns;
    event.error_passive = flight.error_passive;
    const auto on_bus = std::find_if(sender.tx.begin(), sender.tx.end(),
                                     [&](const TxEntry& e) { return e.seq == flight.seq; });
    if (flight.aborted || on_bus == sender.tx.end()) {
      emit(event);
      return;
    }
    const TxEntry& entry = *on_bus;
    event.frame = &entry.frame;
    ++id_stats_[id_key(entry.frame)].error_frames;
    ++sender.stats.tx_errors;
    sender.tec += kTecPerError;
    emit(event);
    if (sender.tec >= kBusOffLimit) {
      enter_bus_off(flight.sender, flight.error_ns);
    } else if (error_state(flight.sender) == ErrorState::error_passive) {
      sender.not_before_ns = flight.end_ns + suspend_ns_;
    }
    return;  // the frame stays at the head of the queue: retransmission
  }

  // The frame that was on the bus, wherever frames queued since have put it in the queue.
  const auto on_bus = std::find_if(sender.tx.begin(), sender.tx.end(),
                                   [&](const TxEntry& e) { return e.seq == flight.seq; });
  if (on_bus == sender.tx.end())
    throw std::logic_error("virtual bus: transmitted frame missing from its queue");
  TxEntry entry = *on_bus;
  sender.tx.erase(on_bus);
  const uint64_t queueing_ns = flight.start_ns - entry.enqueue_ns;
  ++stats_.frames;
  stats_.total_queueing_delay_ns += queueing_ns;
  stats_.max_queueing_delay_ns = std::max(stats_.max_queueing_delay_ns, queueing_ns);
  ++sender.stats.frames_sent;
  sender.stats.max_queueing_delay_ns = std::max(sender.stats.max_queueing_delay_ns, queueing_ns);
  IdStatistics& ids = id_stats_[id_key(entry.frame)];
  ++ids.frames;
  ids.max_queueing_delay_ns = std::max(ids.max_queueing_delay_ns, queueing_ns);
  if (sender.tec > 0) --sender.tec;
  if (flight.error_passive) sender.not_before_ns = flight.end_ns + suspend_ns_;

  BusEvent event;
  event.kind = BusEventKind::frame;
  event.node = flight.sender;
  event.start_ns = flight.start_ns;
  event.time_ns = flight.eof_ns;
  event.frame = &entry.frame;
  event.error_passive = flight.error_passive;
  emit(event);

  uint32_t record = 0;
  bool have_record = false;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    Node& n = nodes_[i];
    const bool own = i == flight.sender;
    if (n.bus_off || (own && !n.receive_own)) continue;
    if (!own && n.rec > 0) n.rec = n.rec > 127 ? 127 : n.rec - 1;
    if (!accepts(n, entry.frame)) continue;  // the controller's filter: not an error, not a drop
    if (!own && ((flight.drop_mask >> i) & 1u)) {
      ++stats_.drops;
      continue;
    }
    if (!have_record) {
      record = allocate_record();
      Record& r = records_[record];
      r.frame = entry.frame;
      r.sender = flight.sender;
      r.eof_ns = flight.eof_ns;
      r.refs = 0;
      have_record = true;
    }
    const uint64_t extra =
        flight.delay_ns + (flight.has_receiver_delay ? flight.receiver_delay_ns[i] : 0);
    if (extra > 0) ++stats_.delays;
    ++records_[record].refs;
    deliveries_.push_back(Delivery{flight.eof_ns + n.rx_latency_ns + extra, delivery_seq_++, record,
                                   static_cast<NodeId>(i)});
    std::push_heap(deliveries_.begin(), deliveries_.end(),
                   [](const Delivery& a, const Delivery& b) { return delivery_later(a, b); });
  }
}

void VirtualBus::deliver(const Delivery& d) {
  Record& r = records_[d.record];
  Node& n = nodes_[d.receiver];
  if (n.rx_count == n.rx.size()) {
    ++n.stats.rx_overflows;
  } else {
    RxFrame& slot = n.rx[(n.rx_head + n.rx_count) % n.rx.size()];
    slot.frame = r.frame;
    slot.sender = r.sender;
    slot.bus_end_ns = r.eof_ns;
    slot.time_ns = d.time_ns;
    ++n.rx_count;
    ++n.stats.frames_received;
  }
  if (--r.refs == 0) free_records_.push_back(d.record);
}

void VirtualBus::enter_bus_off(NodeId node, uint64_t t_ns) {
  Node& n = nodes_[node];
  n.bus_off = true;
  ++bus_off_nodes_;
  n.bus_off_since_ns = t_ns;
  n.recovery_sequences = 0;
  n.stats.frames_lost_bus_off += n.tx.size() + n.scheduled.size();
  n.tx.clear();
  n.scheduled.clear();
  ++n.stats.bus_off_events;
  BusEvent event;
  event.kind = BusEventKind::bus_off;
  event.node = node;
  event.time_ns = t_ns;
  emit(event);
}

void VirtualBus::leave_bus_off(NodeId node, uint64_t t_ns) {
  Node& n = nodes_[node];
  n.bus_off = false;
  --bus_off_nodes_;
  n.tec = 0;
  n.rec = 0;
  n.recovery_sequences = 0;
  n.not_before_ns = 0;
  BusEvent event;
  event.kind = BusEventKind::recovered;
  event.node = node;
  event.time_ns = t_ns;
  emit(event);
}

void VirtualBus::force_bus_off(NodeId node) {
  Node& n = node_at(node);
  if (n.bus_off) return;
  if (in_flight_ && in_flight_->sender == node) {
    // The frame breaks off now; the other nodes see a form or stuff error and signal it.
    InFlight& f = *in_flight_;
    f.corrupt = true;
    f.aborted = true;
    f.error_ns = std::max(now_ns_, f.start_ns);
    f.end_ns = f.error_ns + error_frame_ns_;
  }
  enter_bus_off(node, now_ns_);
}

void VirtualBus::recover(NodeId node) {
  Node& n = node_at(node);
  if (!n.bus_off) return;
  leave_bus_off(node, now_ns_);
}

RuleId VirtualBus::add_fault_rule(const FaultRule& rule) {
  const auto where = [&] { return std::string("add_fault_rule: "); };
  if (!(rule.probability >= 0.0 && rule.probability <= 1.0)) {
    bad(where() + "probability " + std::to_string(rule.probability) + " is outside [0, 1]");
  }
  if (rule.sender && *rule.sender >= nodes_.size())
    bad(where() + "sender " + std::to_string(*rule.sender) + " is not attached");
  if (rule.receiver && *rule.receiver >= nodes_.size()) {
    bad(where() + "receiver " + std::to_string(*rule.receiver) + " is not attached");
  }
  if (rule.receiver && rule.action == FaultAction::corrupt) {
    bad(where() +
        "receiver: a CRC error is signalled to every node, a corrupt rule cannot name one "
        "receiver");
  }
  if (rule.action == FaultAction::delay && rule.delay_ns == 0)
    bad(where() + "delay_ns: a delay rule needs delay_ns > 0");
  if (rule.action != FaultAction::delay && rule.delay_ns != 0)
    bad(where() + "delay_ns: only a delay rule takes delay_ns");
  if (rule.id) {
    const bool ext = rule.extended.value_or(true);
    if (*rule.id > (ext ? protocol::kMaxExtendedId : protocol::kMaxStandardId)) {
      char text[16];
      std::snprintf(text, sizeof text, "%X", static_cast<unsigned>(*rule.id));
      bad(where() + "id 0x" + text + " is too wide for " + (ext ? "an extended" : "a standard") +
          " identifier");
    }
  }
  rules_.push_back(Rule{rule, next_rule_id_, {}});
  return next_rule_id_++;
}

void VirtualBus::remove_fault_rule(RuleId rule) {
  rules_.erase(
      std::remove_if(rules_.begin(), rules_.end(), [rule](const Rule& r) { return r.id == rule; }),
      rules_.end());
}

void VirtualBus::clear_fault_rules() {
  rules_.clear();
}

RuleCounters VirtualBus::rule_counters(RuleId rule) const {
  for (const Rule& r : rules_) {
    if (r.id == rule) return r.counters;
  }
  return {};
}

void VirtualBus::add_observer(std::function<void(const BusEvent&)> observer) {
  if (observer) observers_.push_back(std::move(observer));
}

void VirtualBus::emit(const BusEvent& event) {
  for (const auto& observer : observers_) observer(event);
}

void VirtualBus::reset_statistics() {
  stats_ = BusStatistics{};
  stats_.window_start_ns = now_ns_;
  stats_.window_end_ns = now_ns_;
  for (auto& [key, ids] : id_stats_) ids = IdStatistics{};
  for (Node& n : nodes_) n.stats = NodeStatistics{};
}

}  // namespace ltp::sim::can
