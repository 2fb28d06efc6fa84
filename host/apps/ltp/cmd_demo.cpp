// ltp demo info|check|export: a demonstration file (.ltpdemo) read offline, without a daemon,
// by the user's own process (so export writes where the user may write, as the user):
//
//   ltp demo info FILE               header, samples, duration, and any damage the reader skipped
//   ltp demo check FILE              exit 0 only for a whole file with finite samples in time order
//   ltp demo export FILE CSV [--overwrite]
//
// Exit statuses: 0 done (check: the file is whole), 1 the file is damaged, implausible or
// unreadable (the message says where), 2 bad usage.
#include <cmath>
#include <cstdio>
#include <string>

#include "ltp/command.hpp"
#include "ltp/teach/recording_file.hpp"

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: ltp demo info FILE\n"
               "       ltp demo check FILE\n"
               "       ltp demo export FILE CSV [--overwrite]\n");
  return ltp::cli::kExitUsage;
}

// The first sample that cannot be a state of an arm: not finite, or earlier than the one before.
std::string implausible(const ltp::teach::Demonstration& d) {
  for (std::size_t k = 0; k < d.samples.size(); ++k) {
    const ltp::teach::Sample& s = d.samples[k];
    if (!std::isfinite(s.time_s) || (k > 0 && s.time_s < d.samples[k - 1].time_s)) {
      return "sample " + std::to_string(k) + ": time " + std::to_string(s.time_s) +
             " s is not after the one before";
    }
    for (int j = 0; j < d.info.joint_count; ++j) {
      const auto i = static_cast<std::size_t>(j);
      if (!std::isfinite(s.q_rad[i]) || !std::isfinite(s.qd_rad_s[i]) ||
          !std::isfinite(s.tau_ext_nm[i])) {
        return "sample " + std::to_string(k) + ": joint " + std::to_string(j + 1) +
               " is not finite";
      }
    }
  }
  return "";
}

int run_demo(ltp::cli::Args args) {
  if (args.size() < 2) return usage();
  const std::string_view verb = args[0];
  const std::string file(args[1]);
  const bool overwrite = args.size() == 4 && args[3] == "--overwrite";
  if (verb == "export" ? !(args.size() == 3 || overwrite) : args.size() != 2) return usage();
  if (verb != "info" && verb != "check" && verb != "export") return usage();
  ltp::teach::ReadReport report;
  ltp::teach::Demonstration demo;
  try {
    demo = ltp::teach::read_demonstration(file, &report);
  } catch (const ltp::teach::FileError& e) {
    std::fprintf(stderr, "ltp demo: %s\n", e.what());
    return ltp::cli::kExitFailure;
  }
  const std::string damaged = ltp::teach::describe_damage(report);
  const std::string odd = implausible(demo);
  if (verb == "info") {
    const double duration =
        demo.samples.size() < 2 ? 0.0 : demo.samples.back().time_s - demo.samples.front().time_s;
    std::printf("file %s\nrobot %s\njoints %d\nrate_hz %.6g\nsamples %lld\nseconds %.3f\n",
                file.c_str(), demo.info.robot_name.c_str(), demo.info.joint_count,
                demo.info.rate_hz, static_cast<long long>(report.records), duration);
    std::printf("damage %s\n", damaged.empty() ? "none" : damaged.c_str());
    std::printf("implausible %s\n", odd.empty() ? "none" : odd.c_str());
    return ltp::cli::kExitOk;
  }
  if (verb == "check") {
    if (!damaged.empty() || !odd.empty()) {
      std::fprintf(stderr, "ltp demo check: %s: %s\n", file.c_str(),
                   (!damaged.empty() ? "damaged: " + damaged : odd).c_str());
      return ltp::cli::kExitFailure;
    }
    std::printf("%s: whole, %lld samples\n", file.c_str(), static_cast<long long>(report.records));
    return ltp::cli::kExitOk;
  }
  try {
    ltp::teach::export_csv(demo, std::string(args[2]), overwrite);
  } catch (const ltp::teach::FileError& e) {
    std::fprintf(stderr, "ltp demo export: %s\n", e.what());
    return ltp::cli::kExitFailure;
  }
  std::printf("%lld samples written to %s\n", static_cast<long long>(report.records),
              std::string(args[2]).c_str());
  if (!damaged.empty())
    std::fprintf(stderr, "ltp demo export: warning: the file is damaged: %s\n", damaged.c_str());
  return ltp::cli::kExitOk;
}

}  // namespace

static const ltp::cli::Registration kDemo{
    "demo", "a demonstration file offline: info | check | export FILE [CSV]", run_demo};
