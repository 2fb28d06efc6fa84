// A discrete-event model of one CAN (classic or FD) bus in simulated time.
//
// Time is an integer count of nanoseconds that only the caller moves (advance_to). Nodes
// attach, queue frames in a per-node transmit queue ordered by priority (like a controller's
// TX buffers in priority mode), and whenever the bus is idle the pending frames of all nodes
// arbitrate by identifier (ISO 11898-1: lowest arbitration field wins, a standard frame beats
// an extended frame of the same base identifier). The winner occupies the bus for its exact
// bit time (ltp/protocol/bit_timing.hpp: the stuff bits of its own bit pattern, the nominal
// and the data phase at their rates, the 3-bit interframe space), and every other node that
// is not bus-off (and whose acceptance filters take it) receives it at its end of frame plus
// that node's latency.
//
// Faults: rules (by identifier, sender, n-th match, probability from a seeded generator) drop
// a frame for its receivers, corrupt it (the receivers see a CRC error: an error frame
// follows, nobody receives it, the sender retransmits it, the fault-confinement counters
// move as ISO 11898-1 says, which can put a node error-passive or bus-off) or delay its
// delivery. A node can be forced bus-off; it recovers after 128 sequences of 11 recessive
// bits or by a call. docs/virtual-bus.md describes the model and what it leaves out.
//
// Steady state allocates nothing: queues are sized at attach, the delivery heap and the
// record pool grow only to their high-water mark (tests/sim/can/alloc_test.cpp checks it).
// One bus is used from one thread at a time; it has no locks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "ltp/protocol/bit_timing.hpp"
#include "ltp/protocol/frame.hpp"

namespace ltp::sim::can {

using protocol::CanFrame;
using NodeId = uint16_t;

inline constexpr uint64_t kNever = std::numeric_limits<uint64_t>::max();
inline constexpr std::size_t kMaxNodes = 64;

// Bits of the error frame that follows a CRC error, after the ACK delimiter: the receivers'
// 6-bit error flag, one more bit of the transmitter's own flag (it sees the first dominant
// bit of the receivers' flag in its end-of-frame field and starts its flag one bit later),
// the 8-bit error delimiter and the 3-bit intermission.
inline constexpr uint32_t kErrorFrameBits = 6 + 1 + 8 + 3;
// Bits from the ACK delimiter (exclusive) to the end of a good frame: EOF 7 + intermission 3.
inline constexpr uint32_t kTailAfterAckBits = 7 + 3;
// Recessive bits a bus-off node must see in a row, and how many such sequences, to recover.
inline constexpr uint32_t kRecoverySequenceBits = 11;
inline constexpr uint32_t kRecoverySequences = 128;
// Extra bits an error-passive transmitter waits after the intermission ("suspend
// transmission") before it may start another frame.
inline constexpr uint32_t kSuspendTransmissionBits = 8;

enum class Stuffing : uint8_t { exact, worst_case };

struct BusSettings {
  uint32_t nominal_bit_s = 1'000'000;  // arbitration phase rate
  uint32_t data_bit_s = 5'000'000;     // data phase rate of FD frames with bit-rate switching
  bool fd = true;                      // the controllers accept CAN FD frames
  Stuffing stuffing = Stuffing::exact;
  uint64_t rx_latency_ns = 0;           // default of NodeSettings::rx_latency_ns
  std::size_t tx_queue_capacity = 32;   // default of NodeSettings::tx_queue_capacity
  std::size_t rx_queue_capacity = 256;  // default of NodeSettings::rx_queue_capacity
  bool auto_bus_off_recovery = true;    // recover after 128 x 11 recessive bits, else by call
  uint64_t seed = 1;                    // fault-injection probabilities
};

// A receive acceptance filter, as a controller's or a CAN_RAW socket's: the node takes a
// frame when (frame.id & mask) == (id & mask) and, if `extended` is set, the format matches.
struct RxFilter {
  uint32_t id = 0;
  uint32_t mask = 0;
  std::optional<bool> extended;
};

// Which queued frame a node offers to arbitration: the highest-priority one (controller TX
// buffers in priority mode, e.g. FDCAN TFQM = 1) or the oldest (a TX FIFO, FDCAN TFQM = 0,
// as board/stm32g474 configures it: a low-priority frame queued first blocks the node's later
// high-priority frames).
enum class TxOrder : uint8_t { priority, fifo };

struct NodeSettings {
  TxOrder tx_order = TxOrder::priority;
  std::optional<uint64_t> rx_latency_ns;         // end of frame to the node's receive queue
  std::optional<std::size_t> tx_queue_capacity;  // frames waiting to be sent
  std::optional<std::size_t> rx_queue_capacity;  // frames received and not yet read
  std::vector<RxFilter> rx_filters;              // empty: every frame; else any that matches
  bool receive_own_frames = false;  // own frames come back once sent (CAN_RAW_RECV_OWN_MSGS)
};

enum class SendStatus : uint8_t {
  queued,
  unknown_node,
  malformed_frame,  // protocol::is_well_formed is false, or an FD frame on a bus without FD
  queue_full,
  bus_off,
  in_the_past,  // send_at with a time before now
};
std::string_view to_string(SendStatus status);

enum class ErrorState : uint8_t { error_active, error_passive, bus_off };
std::string_view to_string(ErrorState state);

struct RxFrame {
  CanFrame frame;
  NodeId sender = 0;
  uint64_t bus_end_ns = 0;  // end of frame on the bus (last EOF bit)
  uint64_t time_ns = 0;     // when it reached this node's receive queue
};

enum class FaultAction : uint8_t {
  drop,     // the frame is sent and acknowledged, but the receivers (or one) never get it
  corrupt,  // the receivers see a CRC error: error frame, no delivery, retransmission
  delay,    // delivered delay_ns later than the latency says
};

// A fault rule matches a transmission attempt when every condition that is set holds.
struct FaultRule {
  FaultAction action = FaultAction::drop;
  std::optional<uint32_t> id;  // (frame.id & id_mask) == (*id & id_mask) ...
  uint32_t id_mask = protocol::kMaxExtendedId;
  std::optional<bool> extended;  // ... and, if set, the identifier's format
  std::optional<NodeId> sender;
  std::optional<NodeId> receiver;  // drop and delay only: affect only this receiver
  uint64_t nth = 0;                // 0: every match; n >= 1: only the n-th matching attempt
  double probability = 1.0;        // of firing when it matches, in [0, 1]
  uint64_t delay_ns = 0;           // delay only, > 0
  uint64_t max_fires = kNever;     // stop firing after this many times
};
using RuleId = uint32_t;

struct RuleCounters {
  uint64_t matches = 0;
  uint64_t fires = 0;
};

struct NodeStatistics {
  uint64_t frames_sent = 0;          // transmitted without error
  uint64_t frames_received = 0;      // placed in the receive queue
  uint64_t send_rejected = 0;        // send() not queued, for any reason
  uint64_t tx_errors = 0;            // own frames hit by an error frame
  uint64_t rx_overflows = 0;         // received frames lost because the receive queue was full
  uint64_t frames_lost_bus_off = 0;  // queued frames discarded on entering bus-off
  uint64_t bus_off_events = 0;
  uint64_t max_queueing_delay_ns = 0;  // send() to start of its successful transmission
};

struct IdStatistics {
  uint64_t frames = 0;        // transmitted without error
  uint64_t error_frames = 0;  // attempts destroyed by an error frame
  uint64_t max_queueing_delay_ns = 0;
};

struct BusStatistics {
  uint64_t window_start_ns = 0;
  uint64_t window_end_ns = 0;  // now
  uint64_t busy_ns = 0;        // frames and error frames ended in the window, IFS included
  uint64_t frames = 0;         // transmitted without error
  uint64_t error_frames = 0;
  uint64_t drops = 0;             // receptions removed by drop rules
  uint64_t delays = 0;            // receptions delayed by delay rules
  uint64_t arbitration_ties = 0;  // same arbitration field from two nodes at once
  uint64_t max_queueing_delay_ns = 0;
  uint64_t total_queueing_delay_ns = 0;  // of the successful transmissions
  double load() const {
    const uint64_t span = window_end_ns - window_start_ns;
    return span == 0 ? 0.0 : static_cast<double>(busy_ns) / static_cast<double>(span);
  }
};

enum class BusEventKind : uint8_t { frame, error_frame, bus_off, recovered };

// What an observer (a logger, a trace) sees, in time order of the bus.
struct BusEvent {
  BusEventKind kind = BusEventKind::frame;
  NodeId node = 0;                  // the sender, or the node that changed state
  uint64_t start_ns = 0;            // start of frame (frame, error_frame)
  uint64_t time_ns = 0;             // end of frame (last EOF bit), error signalled, state change
  const CanFrame* frame = nullptr;  // frame, error_frame; valid only during the callback
  bool error_passive = false;       // the sender was error-passive (its frame carries ESI = 1)
};

class VirtualBus {
 public:
  // Throws std::invalid_argument naming the field for settings that make no bus.
  explicit VirtualBus(BusSettings settings = {});

  // Throws std::invalid_argument for an empty or duplicate name, more than kMaxNodes nodes,
  // or a zero queue capacity.
  NodeId attach(std::string name, NodeSettings settings = {});
  std::size_t node_count() const { return nodes_.size(); }
  const std::string& node_name(NodeId node) const;  // throws std::out_of_range
  // Replace a node's acceptance filters (empty: accept every frame). Frames already received
  // or on their way stay.
  void set_rx_filters(NodeId node, std::vector<RxFilter> filters);

  // Queue a frame at the current time. Anything but `queued` leaves all state as it was
  // (except the node's send_rejected counter).
  SendStatus send(NodeId node, const CanFrame& frame);
  // Queue a frame as of a later time t_ns >= now (e.g. the firmware tick that produced it,
  // when the caller steps the bus more coarsely): it competes from t_ns on, exactly as if
  // send() were called at t_ns. Such frames count against the transmit queue's capacity from
  // this call on, and vanish like queued ones if the node goes bus-off before t_ns.
  SendStatus send_at(NodeId node, const CanFrame& frame, uint64_t t_ns);

  // Run the bus up to t_ns: transmissions that start before t_ns, deliveries, state changes
  // at or before t_ns. A frame queued at time t competes in an arbitration at t, so a
  // transmission starting exactly at t_ns waits for the next call. Throws
  // std::invalid_argument (nothing changes) if t_ns is before now.
  void advance_to(uint64_t t_ns);
  uint64_t now_ns() const { return now_ns_; }
  // The earliest time at which advancing would change something, or kNever.
  uint64_t next_event_ns() const;

  // Oldest received frame of the node, if any. Frames arrive in order of their time_ns.
  bool receive(NodeId node, RxFrame& out);
  std::size_t rx_pending(NodeId node) const;
  std::size_t tx_pending(NodeId node) const;

  // Fault injection. add_fault_rule throws std::invalid_argument naming the field that is
  // wrong (probability outside [0, 1], unknown node, receiver with corrupt, ...).
  RuleId add_fault_rule(const FaultRule& rule);
  void remove_fault_rule(RuleId rule);  // unknown ids are ignored
  void clear_fault_rules();
  RuleCounters rule_counters(RuleId rule) const;  // zeros for unknown ids

  // Bus-off now: the node stops sending and receiving, its queued frames vanish.
  void force_bus_off(NodeId node);
  // Leave bus-off now (counters reset), as a restart request does.
  void recover(NodeId node);
  ErrorState error_state(NodeId node) const;
  uint32_t transmit_error_count(NodeId node) const;
  uint32_t receive_error_count(NodeId node) const;

  // Called for each event as the bus processes it (inside advance_to / force_bus_off /
  // recover). Observers must not call back into the bus.
  void add_observer(std::function<void(const BusEvent&)> observer);

  const BusStatistics& statistics() const { return stats_; }
  const NodeStatistics& node_statistics(NodeId node) const;
  // Per identifier; key = id | 0x80000000 for extended identifiers.
  const std::unordered_map<uint32_t, IdStatistics>& id_statistics() const { return id_stats_; }
  static uint32_t id_key(const CanFrame& frame) {
    return frame.id | (frame.extended ? 0x8000'0000u : 0u);
  }
  // Start a new statistics window at now (load, counts, maxima; node counters too).
  void reset_statistics();

  const BusSettings& settings() const { return settings_; }
  // Bus time of a frame as this bus counts it (stuffing per settings, IFS included).
  uint64_t frame_time_ns(const CanFrame& frame) const;

  // ISO 11898-1 arbitration order as one number: lower wins. Data frames only.
  static uint32_t arbitration_key(const CanFrame& frame);

 private:
  struct TxEntry {
    CanFrame frame;
    protocol::FrameBits bits;
    uint64_t enqueue_ns = 0;
    uint64_t seq = 0;
    uint32_t key = 0;
  };
  struct Node {
    std::string name;
    uint64_t rx_latency_ns = 0;
    std::vector<RxFilter> filters;
    bool receive_own = false;
    std::size_t tx_capacity = 0;
    bool fifo = false;               // TxOrder::fifo
    std::vector<TxEntry> tx;         // sorted, the frame the node offers next at the back
    std::vector<TxEntry> scheduled;  // send_at frames not yet due, latest first
    std::vector<RxFrame> rx;         // ring buffer
    std::size_t rx_head = 0;
    std::size_t rx_count = 0;
    uint32_t tec = 0;
    uint32_t rec = 0;
    bool bus_off = false;
    uint64_t bus_off_since_ns = 0;
    uint32_t recovery_sequences = 0;
    uint64_t not_before_ns = 0;  // suspend transmission of an error-passive sender
    NodeStatistics stats;
  };
  struct InFlight {
    NodeId sender = 0;
    uint64_t seq = 0;  // of the TxEntry on the bus: the sender's queue may change meanwhile
    uint64_t start_ns = 0;
    uint64_t end_ns = 0;    // bus free again (after the intermission)
    uint64_t eof_ns = 0;    // last bit of end of frame (good frame)
    uint64_t error_ns = 0;  // error signalled (corrupted frame)
    bool corrupt = false;
    bool aborted = false;  // sender forced bus-off mid-frame: no retransmission
    bool error_passive = false;
    uint64_t drop_mask = 0;  // receivers that miss it
    uint64_t delay_ns = 0;   // for all receivers
    uint64_t receiver_delay_ns[kMaxNodes] = {};
    bool has_receiver_delay = false;
  };
  struct Record {  // a transmitted frame waiting for deliveries
    CanFrame frame;
    NodeId sender = 0;
    uint64_t eof_ns = 0;
    uint32_t refs = 0;
  };
  struct Delivery {
    uint64_t time_ns = 0;
    uint64_t seq = 0;
    uint32_t record = 0;
    NodeId receiver = 0;
  };
  struct Rule {
    FaultRule rule;
    RuleId id = 0;
    RuleCounters counters;
  };

  static bool accepts(const Node& node, const CanFrame& frame);
  Node& node_at(NodeId node);
  const Node& node_at(NodeId node) const;
  uint64_t bits_ns(uint32_t nominal_bits) const;
  uint64_t pending_start_ns() const;
  uint64_t next_release_ns(NodeId& which) const;
  void insert_tx(Node& n, const TxEntry& entry);
  uint64_t next_recovery_ns(NodeId& which) const;
  void start_transmission(uint64_t start_ns);
  void complete_transmission();
  void deliver(const Delivery& d);
  void enter_bus_off(NodeId node, uint64_t t_ns);
  void leave_bus_off(NodeId node, uint64_t t_ns);
  void count_recovery_until(uint64_t t_ns);
  void apply_fault_rules(const TxEntry& entry, InFlight& flight);
  bool rule_matches(const FaultRule& rule, const TxEntry& entry, NodeId sender) const;
  double next_uniform();
  void emit(const BusEvent& event);
  uint32_t allocate_record();

  BusSettings settings_;
  uint64_t now_ns_ = 0;
  uint64_t send_seq_ = 0;
  uint64_t delivery_seq_ = 0;
  uint64_t rng_state_ = 0;
  std::vector<Node> nodes_;
  std::optional<InFlight> in_flight_;
  std::size_t bus_off_nodes_ = 0;
  uint64_t sequence_ns_ = 0;     // kRecoverySequenceBits at the nominal rate
  uint64_t error_frame_ns_ = 0;  // kErrorFrameBits
  uint64_t suspend_ns_ = 0;      // kSuspendTransmissionBits
  uint64_t bus_free_ns_ = 0;
  uint64_t gap_start_ns_ = 0;         // start of the current run of recessive bits
  std::vector<Delivery> deliveries_;  // min-heap by (time, seq)
  std::vector<Record> records_;
  std::vector<uint32_t> free_records_;
  std::vector<Rule> rules_;
  RuleId next_rule_id_ = 1;
  std::vector<std::function<void(const BusEvent&)>> observers_;
  BusStatistics stats_;
  std::unordered_map<uint32_t, IdStatistics> id_stats_;
};

}  // namespace ltp::sim::can
