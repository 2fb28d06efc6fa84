#include "ltp/host/grip_damping.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ltp::host {
namespace {

[[noreturn]] void reject(const char* field, double value, const char* rule) {
  std::ostringstream msg;
  msg << "GripDampingSettings." << field << " = " << value << ": " << rule;
  throw std::invalid_argument(msg.str());
}

void check_positive(const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0) reject(field, value, "must be finite and > 0");
}

}  // namespace

void validate(const GripDampingSettings& s) {
  if (!std::isfinite(s.max_factor) || s.max_factor < 1.0)
    reject("max_factor", s.max_factor, "must be finite and >= 1 (1: off)");
  check_positive("band_low_hz", s.band_low_hz);
  check_positive("band_high_hz", s.band_high_hz);
  if (s.band_high_hz <= s.band_low_hz)
    reject("band_high_hz", s.band_high_hz, "must be above band_low_hz");
  check_positive("window_s", s.window_s);
  if (!std::isfinite(s.ratio_start) || s.ratio_start < 0.0 || s.ratio_start >= 1.0) {
    reject("ratio_start", s.ratio_start, "must be in [0, 1)");
  }
  if (!std::isfinite(s.ratio_full) || s.ratio_full <= s.ratio_start || s.ratio_full > 1.0) {
    reject("ratio_full", s.ratio_full, "must be above ratio_start and at most 1");
  }
  if (!std::isfinite(s.floor_nm) || s.floor_nm < 0.0)
    reject("floor_nm", s.floor_nm, "must be finite and >= 0");
  check_positive("attack_s", s.attack_s);
  check_positive("release_s", s.release_s);
}

GripDamping::GripDamping(const GripDampingSettings& s) : s_(s) {
  validate(s_);
}

void GripDamping::reset(int joints) {
  n_ = joints;
  hp_z1_.setZero(n_);
  hp_z2_.setZero(n_);
  lp_z1_.setZero(n_);
  lp_z2_.setZero(n_);
  energy_band_.setZero(n_);
  energy_all_.setZero(n_);
  factor_ = 1.0;
  ratio_ = 0.0;
}

void GripDamping::change_settings(const GripDampingSettings& s) {
  validate(s);
  s_ = s;
  designed_dt_s_ = 0.0;  // redesign the filters at the next update
}

// Second-order Butterworth sections by the bilinear transform with the cut-off prewarped
// (K = tan(pi fc dt)). A low-pass cut-off at or above 0.4 of the sampling rate is dropped (a
// slow host cycle: the band's upper edge is then the sampling itself).
void GripDamping::design(double dt_s) {
  const double q = std::numbers::sqrt2 / 2.0;
  const auto section = [&](double fc_hz, bool high) {
    const double k = std::tan(std::numbers::pi * fc_hz * dt_s);
    const double norm = 1.0 / (1.0 + k / q + k * k);
    Biquad b;
    b.b0 = high ? norm : k * k * norm;
    b.b1 = high ? -2.0 * b.b0 : 2.0 * b.b0;
    b.b2 = b.b0;
    b.a1 = 2.0 * (k * k - 1.0) * norm;
    b.a2 = (1.0 - k / q + k * k) * norm;
    return b;
  };
  const double nyquist_share = 0.4 / dt_s;
  high_pass_ = s_.band_low_hz < nyquist_share ? section(s_.band_low_hz, true) : Biquad{};
  low_pass_ = s_.band_high_hz < nyquist_share ? section(s_.band_high_hz, false) : Biquad{};
  designed_dt_s_ = dt_s;
}

double GripDamping::update(const VectorX& tau_ext_hat_nm, double dt_s) {
  if (tau_ext_hat_nm.size() != n_) {
    throw std::invalid_argument("GripDamping::update: tau_ext_hat has " +
                                std::to_string(tau_ext_hat_nm.size()) +
                                " entries, reset() was given " + std::to_string(n_));
  }
  if (!std::isfinite(dt_s) || dt_s <= 0.0)
    throw std::invalid_argument("GripDamping::update: dt_s must be finite and > 0");
  if (!tau_ext_hat_nm.allFinite())
    throw std::invalid_argument("GripDamping::update: tau_ext_hat must be finite");
  if (s_.max_factor <= 1.0) {
    factor_ = 1.0;
    ratio_ = 0.0;
    return factor_;
  }
  if (dt_s != designed_dt_s_) design(dt_s);

  const double average = std::min(1.0, dt_s / s_.window_s);
  const double floor_sq = s_.floor_nm * s_.floor_nm;
  double ratio_sum = 0.0;
  int counted = 0;
  for (int i = 0; i < n_; ++i) {
    const double x = tau_ext_hat_nm[i];
    const double h = high_pass_.b0 * x + hp_z1_[i];
    hp_z1_[i] = high_pass_.b1 * x - high_pass_.a1 * h + hp_z2_[i];
    hp_z2_[i] = high_pass_.b2 * x - high_pass_.a2 * h;
    const double band = low_pass_.b0 * h + lp_z1_[i];
    lp_z1_[i] = low_pass_.b1 * h - low_pass_.a1 * band + lp_z2_[i];
    lp_z2_[i] = low_pass_.b2 * h - low_pass_.a2 * band;
    energy_band_[i] += average * (band * band - energy_band_[i]);
    energy_all_[i] += average * (x * x - energy_all_[i]);
    if (energy_all_[i] > floor_sq) {
      ratio_sum += std::sqrt(std::min(1.0, energy_band_[i] / energy_all_[i]));
      ++counted;
    }
  }
  ratio_ = counted > 0 ? ratio_sum / counted : 0.0;
  const double drive =
      std::clamp((ratio_ - s_.ratio_start) / (s_.ratio_full - s_.ratio_start), 0.0, 1.0);
  const double target = 1.0 + (s_.max_factor - 1.0) * drive;
  const double time_constant_s = target > factor_ ? s_.attack_s : s_.release_s;
  factor_ += std::min(1.0, dt_s / time_constant_s) * (target - factor_);
  return factor_;
}

}  // namespace ltp::host
