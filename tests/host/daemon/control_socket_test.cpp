// The control socket (host/daemon control_socket.hpp): a real Unix domain socket, the server
// polled as the daemon's cycle does, the client in another thread.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "ltp/daemon/control_socket.hpp"

namespace {

using ltp::daemon::ControlError;
using ltp::daemon::ControlReply;
using ltp::daemon::ControlServer;

std::string socket_path(const char* tag) {
  return (std::filesystem::temp_directory_path() /
          ("ltp_ctl_" + std::to_string(::getpid()) + "_" + tag + ".sock"))
      .string();
}

// Polls the server until the client's future is ready.
template <typename T>
T serve_until(ControlServer& server, std::future<T>& f, const ControlServer::Handler& h) {
  while (f.wait_for(std::chrono::milliseconds(1)) != std::future_status::ready) server.poll(h);
  return f.get();
}

std::string echo(std::string_view line) {
  if (line == "list")
    return ltp::daemon::response_ok(
        "ok-looking line\nerror-free line\nerror refused lookalike\nplain", "2 items");
  if (line == "bad") return ltp::daemon::response_error("refused", "no, because");
  return ltp::daemon::response_ok({}, std::string("got ") + std::string(line));
}

TEST(ControlSocket, RequestAndResponse) {
  const std::string path = socket_path("rr");
  ControlServer server(path);
  auto f = std::async(std::launch::async,
                      [&] { return ltp::daemon::control_request(path, "mode passive"); });
  const ControlReply r = serve_until(server, f, echo);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.text, "got mode passive");
  EXPECT_TRUE(r.data_lines.empty());
}

TEST(ControlSocket, DataLinesThatLookLikeFinalLinesSurvive) {
  const std::string path = socket_path("data");
  ControlServer server(path);
  auto f =
      std::async(std::launch::async, [&] { return ltp::daemon::control_request(path, "list"); });
  const ControlReply r = serve_until(server, f, echo);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.text, "2 items");
  ASSERT_EQ(r.data_lines.size(), 4u);
  EXPECT_EQ(r.data_lines[0], "ok-looking line");
  EXPECT_EQ(r.data_lines[1], "error-free line");
  EXPECT_EQ(r.data_lines[2], "error refused lookalike");
  EXPECT_EQ(r.data_lines[3], "plain");
}

TEST(ControlSocket, ErrorsCarryTheirKind) {
  const std::string path = socket_path("err");
  ControlServer server(path);
  auto f =
      std::async(std::launch::async, [&] { return ltp::daemon::control_request(path, "bad"); });
  const ControlReply r = serve_until(server, f, echo);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.kind, "refused");
  EXPECT_EQ(r.text, "no, because");
}

TEST(ControlSocket, NoDaemonIsReportedClearly) {
  const std::string path = socket_path("none");
  std::filesystem::remove(path);
  try {
    ltp::daemon::control_request(path, "status");
    FAIL() << "no exception";
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("ltpd is not running (no control socket at " + path),
              std::string::npos)
        << e.what();
    EXPECT_FALSE(e.timed_out());
  }
}

TEST(ControlSocket, StaleSocketIsReplacedLiveOneIsNot) {
  const std::string path = socket_path("stale");
  {
    // A socket file nobody listens on: what a killed daemon leaves.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    std::filesystem::remove(path);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ::close(fd);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  try {
    ltp::daemon::control_request(path, "status");
    FAIL() << "no exception";
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("stale"), std::string::npos) << e.what();
  }
  ControlServer server(path);  // replaces the stale file
  try {
    ControlServer second(path);
    FAIL() << "a second server started";
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("another ltpd is already running"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(std::filesystem::exists(path));  // the refused second left the first's socket alone
}

TEST(ControlSocket, RefusesToReplaceANonSocketFile) {
  const std::string path = socket_path("file");
  { std::ofstream(path) << "data"; }
  EXPECT_THROW(ControlServer s(path), ControlError);
  EXPECT_TRUE(std::filesystem::exists(path));
  std::filesystem::remove(path);
}

TEST(ControlSocket, SocketFileIsRemovedWithTheServer) {
  const std::string path = socket_path("rm");
  {
    ControlServer s(path);
    EXPECT_TRUE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ControlSocket, OverlongLineIsAnsweredWithAnErrorAndTheClientDropped) {
  const std::string path = socket_path("long");
  ControlServer server(path);
  int handled = 0;
  auto h = [&](std::string_view l) {
    ++handled;
    return echo(l);
  };
  auto f = std::async(std::launch::async, [&] {
    return ltp::daemon::control_request(path, std::string(ltp::daemon::kMaxLineBytes + 10, 'x'));
  });
  const ControlReply r = serve_until(server, f, h);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.kind, "usage");
  EXPECT_EQ(handled, 0);
  for (int i = 0; i < 10 && server.clients() > 0; ++i) server.poll(h);
  EXPECT_EQ(server.clients(), 0u);
}

TEST(ControlSocket, SlowDaemonTimesOut) {
  const std::string path = socket_path("slow");
  ControlServer server(path);  // never polled: accepts nothing
  try {
    ltp::daemon::control_request(path, "status", 100);
    FAIL() << "no exception";
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("did not answer within 100 ms"), std::string::npos)
        << e.what();
    EXPECT_TRUE(e.timed_out());
  }
}

TEST(ControlSocket, ManyClientsInTurn) {
  const std::string path = socket_path("many");
  ControlServer server(path);
  auto f = std::async(std::launch::async, [&] {
    int good = 0;
    for (int i = 0; i < 20; ++i)
      good += ltp::daemon::control_request(path, "n " + std::to_string(i)).text ==
              "got n " + std::to_string(i);
    return good;
  });
  EXPECT_EQ(serve_until(server, f, echo), 20);
}

// A deferred request (ltpd's file requests): the client's later requests wait for its answer,
// other clients are served meanwhile, and the answers arrive in the order asked.
TEST(ControlSocket, DeferredAnswerKeepsTheClientsOrderWhileOthersAreServed) {
  const std::string path = socket_path("defer");
  ControlServer server(path);
  ControlServer::RequestId slow_id = 0;
  std::vector<std::string> handled;
  const ControlServer::DeferringHandler h =
      [&](ControlServer::RequestId id, std::string_view line) -> std::optional<std::string> {
    handled.emplace_back(line);
    if (line == "slow") {
      slow_id = id;
      return std::nullopt;
    }
    return echo(line);
  };
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const std::string two = "slow\nafter\n";
  ASSERT_EQ(::send(fd, two.data(), two.size(), 0), static_cast<ssize_t>(two.size()));
  for (int i = 0; i < 1000 && slow_id == 0; ++i) {
    server.poll(h);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_NE(slow_id, 0u);
  EXPECT_EQ(server.deferred(), 1u);
  auto other =
      std::async(std::launch::async, [&] { return ltp::daemon::control_request(path, "other"); });
  EXPECT_EQ(serve_until(server, other, echo).text, "got other");  // not held by the first client
  for (int i = 0; i < 20; ++i) server.poll(h);
  EXPECT_EQ(handled, (std::vector<std::string>{"slow"}));  // "after" waits for slow's answer
  EXPECT_FALSE(server.answer(slow_id + 1000, "ok nobody\n"));
  ASSERT_TRUE(server.answer(slow_id, ltp::daemon::response_ok("data line", "slow done")));
  EXPECT_EQ(server.deferred(), 0u);
  EXPECT_FALSE(server.answer(slow_id, "ok twice\n"));  // answered already
  std::string in;
  for (int i = 0; i < 2000 && in.find("ok got after\n") == std::string::npos; ++i) {
    server.poll(h);
    char buf[256];
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) in.append(buf, static_cast<std::size_t>(n));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(in, "data line\nok slow done\nok got after\n");
  ::close(fd);
}

// A client that gives up (closes) while its request is deferred: the late answer goes nowhere,
// the client is dropped, the server goes on.
TEST(ControlSocket, AClientGoneBeforeItsDeferredAnswerIsDropped) {
  const std::string path = socket_path("gone");
  ControlServer server(path);
  ControlServer::RequestId id = 0;
  const ControlServer::DeferringHandler h = [&](ControlServer::RequestId i,
                                                std::string_view) -> std::optional<std::string> {
    id = i;
    return std::nullopt;
  };
  auto f = std::async(std::launch::async, [&] {
    try {
      ltp::daemon::control_request(path, "slow", 100);
    } catch (const ControlError& e) {
      return std::string(e.what());
    }
    return std::string("answered");
  });
  while (f.wait_for(std::chrono::milliseconds(1)) != std::future_status::ready) server.poll(h);
  EXPECT_NE(f.get().find("did not answer within 100 ms"), std::string::npos);
  ASSERT_NE(id, 0u);
  server.poll(h);
  (void)server.answer(id, "ok late\n");  // to a closed socket: dropped
  for (int i = 0; i < 50 && server.clients() > 0; ++i) server.poll(h);
  EXPECT_EQ(server.clients(), 0u);
  EXPECT_EQ(server.deferred(), 0u);
  auto again =
      std::async(std::launch::async, [&] { return ltp::daemon::control_request(path, "next"); });
  EXPECT_EQ(serve_until(server, again, echo).text, "got next");
}

// A raw connection: connects and sends `bytes` (possibly nothing), reads only when asked.
class RawClient {
 public:
  explicit RawClient(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
    connected_ = ::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~RawClient() { ::close(fd_); }
  bool connected() const { return connected_; }
  // Sends what the socket takes without blocking; returns the bytes sent.
  std::size_t send_some(const std::string& bytes) {
    const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  // Whatever has arrived (nonblocking); "" when nothing, and closed() once the server hung up.
  std::string read_available() {
    std::string got;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        got.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n == 0) closed_ = true;
      break;
    }
    return got;
  }
  bool closed() const { return closed_; }

 private:
  int fd_ = -1;
  bool connected_ = false;
  bool closed_ = false;
};

// Clients that pipeline thousands of requests get one each per poll, and no poll hands out
// more than requests_per_poll: the operator's stop, sent on its own connection while 15 such
// floods are pending (the server's client limit full), is handed out within
// ceil(max_clients / requests_per_poll) = 4 polls (at 250 Hz: 16 ms), not after the floods.
TEST(ControlSocket, APipeliningFloodDoesNotDelayTheOperatorsStop) {
  const std::string path = socket_path("flood");
  ControlServer server(path);
  std::string flood;
  for (int i = 0; i < 3000; ++i) flood += "status\n";
  std::vector<std::unique_ptr<RawClient>> flooders;
  int handled_total = 0, stops = 0, max_per_poll = 0;
  auto h = [&](std::string_view l) {
    ++handled_total;
    if (l == "stop") ++stops;
    return ltp::daemon::response_ok(std::string(200, 's'), "status");
  };
  auto poll_once = [&] {
    for (auto& f : flooders) (void)f->read_available();  // they read, as fast as they like
    const int before = handled_total;
    server.poll(h);
    max_per_poll = std::max(max_per_poll, handled_total - before);
  };
  for (int i = 0; i < 15; ++i) {
    flooders.push_back(std::make_unique<RawClient>(path));
    ASSERT_TRUE(flooders.back()->connected());
    ASSERT_GT(flooders.back()->send_some(flood), 0u);
    poll_once();  // accepted (a full listen backlog would block the next connect)
  }
  for (int i = 0; i < 20; ++i) poll_once();
  ASSERT_EQ(server.clients(), 15u);
  RawClient stop(path);
  ASSERT_EQ(stop.send_some("stop\n"), 5u);
  int polls = 0;
  while (stops == 0 && polls < 100) {
    poll_once();
    ++polls;
  }
  EXPECT_EQ(stops, 1);
  EXPECT_LE(polls, 4) << "polls until the stop was handed out";
  EXPECT_LE(max_per_poll, ltp::daemon::ControlLimits{}.requests_per_poll);
  EXPECT_LT(handled_total, 200) << "the floods (45000 requests) were served before the stop";
  std::string answer;
  for (int i = 0; i < 10 && answer.find("ok status") == std::string::npos; ++i) {
    poll_once();
    answer += stop.read_available();
  }
  EXPECT_NE(answer.find("ok status"), std::string::npos) << answer;
}

// Connections that send nothing cannot lock the operator out: with every slot taken by idle
// connections, a new request evicts the one idle longest and is answered.
TEST(ControlSocket, IdleConnectionsCannotLockTheOperatorOut) {
  const std::string path = socket_path("lockout");
  ControlServer server(path);
  std::vector<std::unique_ptr<RawClient>> idle;
  for (std::size_t i = 0; i < ltp::daemon::ControlLimits{}.max_clients; ++i) {
    idle.push_back(std::make_unique<RawClient>(path));
    server.poll(echo);
  }
  ASSERT_EQ(server.clients(), ltp::daemon::ControlLimits{}.max_clients);
  auto f =
      std::async(std::launch::async, [&] { return ltp::daemon::control_request(path, "stop"); });
  const ControlReply r = serve_until(server, f, echo);
  EXPECT_TRUE(r.ok) << r.text;
  EXPECT_EQ(r.text, "got stop");
  EXPECT_GE(server.dropped().evicted, 1u);
  const std::string bye = idle.front()->read_available();
  EXPECT_NE(bye.find("closed to make room"), std::string::npos) << bye;
}

// An idle connection times out; so does one that stopped reading its answers (a writer that
// never reads fills the socket, then makes no progress), and the server's buffer for it holds
// at most one answer meanwhile.
TEST(ControlSocket, IdleAndNonReadingClientsTimeOut) {
  const std::string path = socket_path("idle");
  ltp::daemon::ControlLimits limits;
  limits.idle_timeout_ms = 100;
  ControlServer server(path, limits);
  RawClient idle(path);
  RawClient writer(path);
  std::string flood;
  for (int i = 0; i < 20000; ++i) flood += "status\n";
  std::size_t sent = 0;
  const std::string big(8000, 'b');
  auto h = [&](std::string_view) { return ltp::daemon::response_ok(big, "status"); };
  server.poll(h);
  ASSERT_EQ(server.clients(), 2u);
  for (int i = 0; i < 5000 && server.clients() > 0; ++i) {
    if (sent < flood.size()) sent += writer.send_some(flood.substr(sent));
    server.poll(h);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(server.clients(), 0u) << "idle " << server.dropped().idle << " overflow "
                                  << server.dropped().output_overflow << " sent " << sent;
  EXPECT_EQ(server.dropped().idle, 2u);
  const std::string idle_bye = idle.read_available();
  EXPECT_NE(idle_bye.find("idle for"), std::string::npos) << idle_bye;
}

// Squatting (issue 13): the default socket is in a folder of the user's, never a bare name in
// the shared temporary folder; ltpd creates that folder 0700 and refuses one that is a link,
// someone else's, or writable by others without the sticky bit; the client trusts a server
// only if it runs as the client's user, root, or the owner of a folder nobody else can write.
TEST(ControlSocket, TheSocketsFolderAndServerAreCheckedAgainstSquatting) {
  ::unsetenv("LTPD_SOCKET");
  ::unsetenv("XDG_RUNTIME_DIR");
  const std::string def = ltp::daemon::default_socket_path();
  EXPECT_TRUE(def == "/run/ltpd/ltpd.sock" ||
              def == "/tmp/ltpd-" + std::to_string(::geteuid()) + "/ltpd.sock")
      << def;

  const auto base =
      std::filesystem::temp_directory_path() / ("ltp_squat_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const auto fresh = base / "mine";
  {
    ControlServer server((fresh / "ltpd.sock").string());
    struct stat st {};
    ASSERT_EQ(::stat(fresh.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0700u);
    auto f = std::async(std::launch::async,
                        [&] { return ltp::daemon::control_request(server.path(), "status"); });
    EXPECT_TRUE(serve_until(server, f, echo).ok);  // served by us: trusted
  }
  std::filesystem::create_directories(base / "real");
  std::filesystem::create_directory_symlink(base / "real", base / "link");
  EXPECT_THROW(ControlServer((base / "link" / "ltpd.sock").string()), ControlError);
  std::filesystem::create_directories(base / "open");
  ::chmod((base / "open").c_str(), 0777);  // world-writable, no sticky bit
  try {
    ControlServer server((base / "open" / "ltpd.sock").string());
    FAIL() << "a world-writable folder without the sticky bit was used";
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("sticky"), std::string::npos) << e.what();
  }
  ::chmod((base / "open").c_str(), 01777);  // as /tmp: allowed
  EXPECT_NO_THROW(ControlServer((base / "open" / "ltpd.sock").string()));
  std::filesystem::remove_all(base);

  // Who may serve: us, root, a service account in a folder only it can write; not another user.
  EXPECT_TRUE(ltp::daemon::trusted_server(1000, 1000, 0, 01777));
  EXPECT_TRUE(ltp::daemon::trusted_server(0, 1000, 0, 01777));
  EXPECT_TRUE(ltp::daemon::trusted_server(998, 1000, 998, 0755));
  EXPECT_FALSE(ltp::daemon::trusted_server(1001, 1000, 0, 01777)) << "another user in /tmp";
  EXPECT_FALSE(ltp::daemon::trusted_server(998, 1000, 998, 0775)) << "its folder is group-writable";
  EXPECT_FALSE(ltp::daemon::trusted_server(1001, 0, 1000, 0700))
      << "root's client, someone else's daemon";
}

TEST(ControlSocket, SplitWords) {
  EXPECT_EQ(ltp::daemon::split_words("  replay  a\t--speed 2 "),
            (std::vector<std::string>{"replay", "a", "--speed", "2"}));
  EXPECT_TRUE(ltp::daemon::split_words("   ").empty());
}

}  // namespace
