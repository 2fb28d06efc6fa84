// ltp bus-budget: worst-case CAN bus load of the protocol's periodic traffic.
#include <charconv>
#include <cstdio>
#include <string>
#include <string_view>

#include "ltp/command.hpp"
#include "ltp/protocol/bus_budget.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ltp bus-budget [--joints N] [--rate-hz HZ] [--profile fd|classic]\n"
    "                      [--nominal-bit-s B] [--data-bit-s B] [--sync yes|no]\n"
    "                      [--max-load-percent P]\n"
    "Worst-case (bit-stuffed) load of one Sync, the reference frames and one state frame per\n"
    "joint each cycle. Defaults: 7 joints, 1000 Hz, fd, 1000000 / 5000000 bit/s, sync yes.\n"
    "--sync no (FD only): the host leaves the Sync out; the reference parts open the cycle.\n"
    "With --max-load-percent, exits 1 when the load is above P.\n"
    "Exit status: 0 ok, 1 load above the limit, 2 bad usage.\n";

bool parse_u32(std::string_view text, uint32_t& out) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc{} && ptr == end;
}

int usage_error(const std::string& message) {
  std::fprintf(stderr, "ltp bus-budget: %s\n%s", message.c_str(), kUsage);
  return ltp::cli::kExitUsage;
}

void print_ns_as_us(uint64_t ns) {
  std::printf("%8llu.%03llu", static_cast<unsigned long long>(ns / 1000),
              static_cast<unsigned long long>(ns % 1000));
}

int run_bus_budget(ltp::cli::Args args) {
  using namespace ltp::protocol;
  BusConfig config;
  uint32_t max_load_percent = 0;
  bool check_load = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string_view option = args[i];
    if (option == "--help" || option == "-h") {
      std::printf("%s", kUsage);
      return ltp::cli::kExitOk;
    }
    if (i + 1 >= args.size())
      return usage_error("option '" + std::string(option) + "' needs a value");
    const std::string_view value = args[++i];
    uint32_t number = 0;
    if (option == "--profile") {
      if (value == "fd") {
        config.profile = Profile::fd;
      } else if (value == "classic") {
        config.profile = Profile::classic;
      } else {
        return usage_error("profile must be 'fd' or 'classic', not '" + std::string(value) + "'");
      }
      continue;
    }
    if (option == "--sync") {
      if (value == "yes") {
        config.sync_frame = true;
      } else if (value == "no") {
        config.sync_frame = false;
      } else {
        return usage_error("sync must be 'yes' or 'no', not '" + std::string(value) + "'");
      }
      continue;
    }
    if (!parse_u32(value, number)) {
      return usage_error("'" + std::string(value) + "' is not a non-negative integer (for " +
                         std::string(option) + ")");
    }
    if (option == "--joints") {
      if (number > 255) return usage_error("joint count must be 1..14");
      config.joint_count = static_cast<uint8_t>(number);
    } else if (option == "--rate-hz") {
      config.cycle_rate_hz = number;
    } else if (option == "--nominal-bit-s") {
      config.rates.nominal_bit_s = number;
    } else if (option == "--data-bit-s") {
      config.rates.data_bit_s = number;
    } else if (option == "--max-load-percent") {
      max_load_percent = number;
      check_load = true;
    } else {
      return usage_error("unknown option '" + std::string(option) + "'");
    }
  }
  BusBudget budget;
  const BudgetError error = compute_bus_budget(config, budget);
  if (error != BudgetError::none) return usage_error(to_string(error));

  const bool fd = config.profile == Profile::fd;
  std::printf("profile %s, %u joints, %u Hz, nominal %u bit/s", fd ? "fd" : "classic",
              config.joint_count, config.cycle_rate_hz, config.rates.nominal_bit_s);
  if (fd) std::printf(", data %u bit/s", config.rates.data_bit_s);
  std::printf(", sync %s", config.sync_frame ? "yes" : "no");
  std::printf("\n\n%-12s %7s %14s %14s\n", "frames", "count", "payload_bytes", "bus_time_us");
  for (const BudgetLine& line : budget.lines) {
    std::printf("%-12s %7u %14u    ", line.what, line.frames, line.payload_bytes);
    print_ns_as_us(line.bus_time_ns);
    std::printf("\n");
  }
  std::printf("%-12s %7s %14s    ", "cycle", "", "");
  print_ns_as_us(budget.cycle_bus_time_ns);
  std::printf(" of ");
  print_ns_as_us(budget.cycle_period_ns);
  std::printf("\n\nframes_per_second %u\nworst_case_load_percent %u.%02u\n",
              budget.frames_per_second, budget.load_centipercent / 100,
              budget.load_centipercent % 100);
  if (check_load && budget.load_centipercent > max_load_percent * 100) {
    std::fprintf(stderr, "ltp bus-budget: load %u.%02u %% is above the limit of %u %%\n",
                 budget.load_centipercent / 100, budget.load_centipercent % 100, max_load_percent);
    return ltp::cli::kExitFailure;
  }
  return ltp::cli::kExitOk;
}

}  // namespace

static const ltp::cli::Registration kBusBudget{
    "bus-budget", "worst-case CAN bus load of the protocol", run_bus_budget};
