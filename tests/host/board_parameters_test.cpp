// The host's parameter block for a board (host::board_parameters): the velocity estimator's
// bandwidth comes from the config's board section, else from the tick rate's rule, and the
// block the firmware gets validates.
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "ltp/host/board_parameters.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/joint/parameters.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

std::string yumi_config_text() {
  std::ifstream in(test::model_path("yumi_arm/yumi_arm.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The YuMi config with its board section replaced.
Model yumi_with_board(const std::string& board_line) {
  std::string text = yumi_config_text();
  const std::size_t at = text.find("\nboard: {");
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, board_line);
  return load_robot_from_config_text(text, "yumi_board.yaml", test::model_path("yumi_arm")).model;
}

joint::JointParameters block(const Model& model, const BoardTuning& tuning) {
  return board_parameters(model, 0, drive_hardware_from_config(model, 0), 0.05, tuning);
}

TEST(BoardParameters, TheVelocityBandwidthIsAQuarterOfTheTickRateUpTo1000) {
  EXPECT_DOUBLE_EQ(default_velocity_bandwidth_rad_s(1000), 250.0);
  EXPECT_DOUBLE_EQ(default_velocity_bandwidth_rad_s(4000), 1000.0);
  EXPECT_DOUBLE_EQ(default_velocity_bandwidth_rad_s(10000), 1000.0);
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  for (const uint32_t hz : {1000u, 4000u, 10000u}) {
    BoardTuning tuning = model.board;
    tuning.tick_rate_hz = hz;
    const joint::JointParameters p = block(model, tuning);
    EXPECT_NEAR(p.velocity_bandwidth_rad_s.to_double(), default_velocity_bandwidth_rad_s(hz), 1e-4)
        << hz << " Hz";
    EXPECT_EQ(joint::validate(p), joint::ParameterError::kOk) << hz << " Hz";
  }
}

// The observer in the block is the design capped by the block's own velocity estimate: the
// YuMi config asks for 70.7 rad/s; its 1 kHz boards (velocity estimate 250 rad/s) get 50 rad/s,
// 4 kHz boards (1000 rad/s) 70.7, and a 1 kHz board told to estimate at 400 rad/s gets 70.7 too.
// k2 of the moving level is about wn^2 (discrete design: a few per cent below).
TEST(BoardParameters, TheBlocksObserverIsCappedByItsOwnVelocityEstimate) {
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  auto k2 = [&](uint32_t hz, std::optional<double> velocity_bandwidth) {
    BoardTuning tuning = model.board;
    tuning.tick_rate_hz = hz;
    tuning.velocity_bandwidth_rad_s = velocity_bandwidth;
    return block(model, tuning).kalman_k2_high_speed_per_s2.to_double();
  };
  EXPECT_NEAR(k2(1000, std::nullopt), 50.0 * 50.0, 0.05 * 2500.0);
  EXPECT_NEAR(k2(4000, std::nullopt), 70.71 * 70.71, 0.05 * 5000.0);
  EXPECT_NEAR(k2(1000, 400.0), 70.71 * 70.71, 0.08 * 5000.0);
}

TEST(BoardParameters, TheConfigsVelocityBandwidthReachesTheBlock) {
  const Model model = yumi_with_board(
      "board: {sizing_posture_rad: [0.0, -0.6, 0.0, 0.5, 0.0, 0.6, 0.0], velocity_bandwidth_rad_s: "
      "400}");
  ASSERT_TRUE(model.board.velocity_bandwidth_rad_s.has_value());
  EXPECT_NEAR(block(model, model.board).velocity_bandwidth_rad_s.to_double(), 400.0, 1e-4);
}

TEST(BoardParameters, AVelocityBandwidthTheBoardCannotRunIsRefusedNamingTheField) {
  // Out of the loader's range: refused when the config loads.
  EXPECT_THROW(yumi_with_board("board: {velocity_bandwidth_rad_s: 0}"), ModelError);
  // Within it but above half the tick rate (1 kHz in this config): the firmware's own check.
  const Model model = yumi_with_board("board: {velocity_bandwidth_rad_s: 900}");
  try {
    block(model, model.board);
    FAIL() << "a 900 rad/s estimator at 1 kHz was accepted";
  } catch (const BoardParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_bandwidth_rad_s"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ltp::host
