#include "ltp/daemon/board_configuration.hpp"

#include <cmath>
#include <cstdio>

#include "ltp/crc/crc32.hpp"
#include "ltp/host/board_parameters.hpp"
#include "ltp/host/dynamics.hpp"

namespace ltp::daemon {
namespace {

std::string hex(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", static_cast<unsigned>(v));
  return b;
}

}  // namespace

const char* to_string(BoardState state) {
  switch (state) {
    case BoardState::unchecked:
      return "unchecked";
    case BoardState::checking:
      return "checking";
    case BoardState::verified:
      return "verified";
    case BoardState::failed:
      return "failed";
  }
  return "?";
}

BoardConfiguration::BoardConfiguration(
    const host::Model& model, const std::array<uint8_t, coordinator::kMaxJoints>& can_node_of_joint,
    protocol::Profile profile, int answer_timeout_cycles)
    : model_(model),
      node_of_joint_(can_node_of_joint),
      profile_(profile),
      timeout_cycles_(answer_timeout_cycles < 1 ? 1 : answer_timeout_cycles),
      joint_count_(model.actuated_joints()) {
  size_blocks(host::sizing_posture_rad(model));  // throws what the config cannot give
}

std::vector<joint::JointParameters> BoardConfiguration::blocks_at(
    const host::VectorX& q_rad) const {
  // board_parameters() adds the reflected rotor (N^2 J_rotor) itself: the links' M_ii here.
  const host::Model links = host::without_rotor_inertia(model_);
  host::Data data(links);
  host::VectorX q = host::VectorX::Zero(model_.coordinates());
  q.tail(joint_count_) = q_rad;
  host::forward_kinematics(links, data, q);
  host::mass_matrix(links, data);
  std::vector<joint::JointParameters> blocks;
  for (int j = 0; j < joint_count_; ++j) {
    const int c = model_.base_coordinates + j;
    blocks.push_back(host::board_parameters(model_, j, host::drive_hardware_from_config(model_, j),
                                            data.M(c, c), model_.board));
  }
  return blocks;
}

void BoardConfiguration::size_blocks(const host::VectorX& measured_q_rad) {
  blocks_ = blocks_at(measured_q_rad);
  for (int j = 0; j < joint_count_; ++j) {
    uint8_t bytes[joint::kParameterBlockBytes];
    joint::serialize(blocks_[static_cast<std::size_t>(j)], bytes, sizeof bytes);
    boards_[static_cast<std::size_t>(j)].block_crc = crc::crc32(bytes, sizeof bytes);
  }
}

void BoardConfiguration::on_response(const protocol::ParameterResponse& response) {
  for (int j = 0; j < joint_count_; ++j) {
    auto& d = downloads_[static_cast<std::size_t>(j)];
    if (d && node_of_joint_[static_cast<std::size_t>(j)] == response.joint) {
      d->on_response(response);
      waited_cycles_[static_cast<std::size_t>(j)] = 0;
    }
  }
}

void BoardConfiguration::push(int joint) {
  for (int j = 0; j < joint_count_; ++j) {
    if (joint >= 0 && j != joint) continue;
    const auto i = static_cast<std::size_t>(j);
    if (downloads_[i]) continue;  // one under way finishes first
    boards_[i].state = BoardState::unchecked;
    force_write_[i] = true;
  }
}

bool BoardConfiguration::ready() const {
  for (int j = 0; j < joint_count_; ++j) {
    if (boards_[static_cast<std::size_t>(j)].state != BoardState::verified) return false;
  }
  return true;
}

std::string BoardConfiguration::not_ready_reason() const {
  for (int j = 0; j < joint_count_; ++j) {
    const BoardStatus& b = boards_[static_cast<std::size_t>(j)];
    const std::string who = "joint " + std::to_string(j + 1) + " (CAN node " +
                            std::to_string(node_of_joint_[static_cast<std::size_t>(j)]) + ")";
    switch (b.state) {
      case BoardState::verified:
        continue;
      case BoardState::failed:
        return who + ": its board does not run the designed parameters: " + b.error +
               " ('ltp params push' to retry)";
      case BoardState::checking:
        return who + ": its parameters are being checked; try again in a moment";
      case BoardState::unchecked:
        return who + ": its parameters are not checked yet (it must answer, in off or safe stop)";
    }
  }
  return "";
}

std::size_t BoardConfiguration::cycle(const coordinator::CoordinatorStatus& status,
                                      std::span<protocol::CanFrame> out,
                                      const std::function<void(const std::string&)>& log) {
  // Entering safe stop: every board is checked again before the arm may be re-armed (one that
  // went missing may have rebooted into its defaults or an old flash record).
  if (status.safe_stop && !was_safe_stop_) {
    for (int j = 0; j < joint_count_; ++j) {
      if (!downloads_[static_cast<std::size_t>(j)])
        boards_[static_cast<std::size_t>(j)].state = BoardState::unchecked;
    }
  }
  was_safe_stop_ = status.safe_stop;

  std::size_t n = 0;
  for (int j = 0; j < joint_count_; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const coordinator::JointStatus& js = status.joints[i];
    BoardStatus& b = boards_[i];
    const bool can_load = js.seen && !js.missing &&
                          (js.state.mode == protocol::JointMode::off ||
                           js.state.mode == protocol::JointMode::safe_stop);
    if (js.missing && !downloads_[i]) b.state = BoardState::unchecked;
    if (b.state == BoardState::unchecked && !downloads_[i] && can_load) {
      downloads_[i].emplace(node_of_joint_[i], blocks_[i], profile_,
                            force_write_[i] ? coordinator::ParameterDownload::Start::write
                                            : coordinator::ParameterDownload::Start::check_first);
      force_write_[i] = false;
      waited_cycles_[i] = 0;
      b.state = BoardState::checking;
    }
    auto& d = downloads_[i];
    if (!d) continue;
    if (!d->finished() && ++waited_cycles_[i] > timeout_cycles_) {
      d->on_timeout();
      waited_cycles_[i] = 0;
    }
    if (d->finished()) {
      ++b.checks;
      if (d->wrote()) ++b.writes;
      const std::string who = "joint " + std::to_string(j + 1) + " (CAN node " +
                              std::to_string(node_of_joint_[i]) + ")";
      if (d->state() == coordinator::ParameterDownload::State::verified) {
        b.state = BoardState::verified;
        b.error.clear();
        b.board_block.clear();
        log(who + ": parameters verified (CRC " + hex(d->block_crc()) +
            (d->wrote() ? ", written" : ", already on the board") + ")");
      } else {
        b.state = BoardState::failed;
        b.error = d->error();
        b.board_block = d->board_block();
        log(who + ": parameter download failed: " + b.error);
      }
      d.reset();
      continue;
    }
    if (n < out.size()) {
      if (const std::optional<protocol::CanFrame> f = d->next_request()) out[n++] = *f;
    }
  }
  return n;
}

}  // namespace ltp::daemon
