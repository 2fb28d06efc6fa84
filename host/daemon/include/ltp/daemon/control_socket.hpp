// The daemon's control interface: a Unix domain stream socket (a path in the file system, no
// network listener), carrying a line-based protocol:
//
//   request:  one line of words separated by spaces, e.g. "replay pick --speed 0.5\n"
//   response: zero or more data lines, then exactly one final line,
//             "ok" or "ok <text>"              the request was carried out
//             "error <kind> <message>"         kind: usage | refused | failed
//   (a data line never starts with "ok" or "error ": the server indents data lines that would)
//
// The server side is polled from the daemon's cycle (never blocks): it accepts clients, reads
// what they sent, hands complete lines to the handler and writes the responses as the socket
// takes them. A handler may defer a request (file work done by another thread): the response
// then comes later through answer(), and until it has, the server hands that client's next
// lines to nobody, so every client gets its responses in the order of its requests while the
// other clients are served on. A request line longer than kMaxLineBytes is answered with an error
// and the client
// dropped. The client side (the `ltp` tool) connects, sends one request and reads the response
// with a timeout.
//
// The cycle's time is the arm's, so no client can take much of it (ControlLimits):
//   - at most requests_per_poll requests are handed out per poll, one per client, in turn
//     (round robin from where the last poll stopped): a client that pipelines thousands of
//     requests gets one per turn, and any other client's request is handed out within
//     ceil(max_clients / requests_per_poll) polls;
//   - a client's lines are read only while it has no unsent output, and a client whose unsent
//     output passes max_output_bytes is dropped (it writes and does not read);
//   - a client that makes no progress for idle_timeout_ms (sends nothing, takes nothing of its
//     answers) and waits for no deferred answer is closed;
//   - when max_clients are connected, a new connection evicts the one that made no progress
//     for the longest (unless it waits for a deferred answer), so idle or stuck connections
//     cannot lock the operator out; only when every client waits for a deferred answer is the
//     new one refused ("too many control clients").
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <sys/types.h>

namespace ltp::daemon {

struct ControlError : std::runtime_error {
  using std::runtime_error::runtime_error;
  ControlError(const std::string& what, bool timed_out)
      : std::runtime_error(what), timed_out_(timed_out) {}
  // The daemon took the request but did not answer in time (it may still carry it out).
  bool timed_out() const { return timed_out_; }

 private:
  bool timed_out_ = false;
};

inline constexpr std::size_t kMaxLineBytes = 4096;

// The path both sides use when none is given: $LTPD_SOCKET, else $XDG_RUNTIME_DIR/ltpd.sock,
// else /run/ltpd/ltpd.sock for root, else /tmp/ltpd-<uid>/ltpd.sock (a folder of the user's,
// not a name in the shared folder that anyone could take first).
std::string default_socket_path();

// The server's side of squatting: the socket's folder is created (0700) if missing, and used
// only if it is a real folder of this user or root, and not writable by others unless sticky
// (as /tmp); throws ControlError saying which. ControlServer calls it.
void prepare_socket_folder(const std::string& socket_path);
// The client's: whether a server process of uid server_uid (SO_PEERCRED) may be trusted by a
// client of my_uid: itself, root, or the owner of the socket's folder when nobody else may
// write there (a service account's /run/ltpd).
bool trusted_server(uid_t server_uid, uid_t my_uid, uid_t folder_owner, mode_t folder_mode);

// Builds responses in the protocol's form.
std::string response_ok(std::string_view data_lines = {}, std::string_view text = {});
std::string response_error(std::string_view kind, std::string_view message);

struct ControlLimits {
  std::size_t max_clients = 16;
  int requests_per_poll = 4;
  std::size_t max_output_bytes = 256 * 1024;
  int64_t idle_timeout_ms = 30000;
};

class ControlServer {
 public:
  using Handler = std::function<std::string(std::string_view request_line)>;
  using RequestId = uint64_t;  // 1, 2, ... per server, one per request line handed out
  // A complete response now, or nullopt: the handler answers `id` later through answer().
  using DeferringHandler =
      std::function<std::optional<std::string>(RequestId id, std::string_view request_line)>;

  // Creates and listens on `path` (mode 0660). A stale socket file (nobody answers on it) is
  // replaced; a live one (another daemon) is not: throws ControlError saying so.
  explicit ControlServer(const std::string& path, ControlLimits limits = {});
  ~ControlServer();  // closes every connection and removes the socket file
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Accepts, reads, answers; returns the number of requests handled. Never blocks.
  int poll(const Handler& handler);
  int poll(const DeferringHandler& handler);
  // The response to a deferred request: queued for its client and written as far as the socket
  // takes it now; the client's next request is handed out at the next poll. False (the
  // response dropped) when that client's connection has already failed or `id` is not waiting.
  bool answer(RequestId id, std::string_view response);
  // Writes what the sockets take now of every pending response, handling no new request (at
  // shutdown). Never blocks.
  void flush_all();

  const std::string& path() const { return path_; }
  std::size_t clients() const { return clients_.size(); }
  std::size_t deferred() const;  // requests handed out and not yet answered
  // Connections closed by the limits: idle, evicted for a new one, output overflow; refused.
  struct Dropped {
    uint64_t idle = 0, evicted = 0, output_overflow = 0, refused = 0;
  };
  const Dropped& dropped() const { return dropped_; }

 private:
  struct Client {
    int fd = -1;
    std::string in;
    std::string out;
    RequestId waiting = 0;       // a deferred request not answered yet: its later lines wait
    bool eof = false;            // the client sent all it will
    bool closing = false;        // drop once `out` is written
    int64_t last_active_ns = 0;  // connected, last sent us something or took some output
  };
  void flush(Client& c);
  void drop_finished();
  void accept_new(int64_t now_ns);
  void read_from(Client& c, int64_t now_ns);

  std::string path_;
  ControlLimits limits_;
  Dropped dropped_;
  std::size_t next_turn_ = 0;  // the client whose request is handed out first next poll
  int listen_fd_ = -1;
  std::vector<Client> clients_;
  RequestId next_id_ = 0;
};

struct ControlReply {
  std::vector<std::string> data_lines;
  bool ok = false;
  std::string kind;  // "" for ok; usage | refused | failed
  std::string text;  // ok's text or the error message
};

// Sends one request and waits up to timeout_ms for the complete response. Throws ControlError
// when the daemon cannot be reached ("ltpd is not running (no socket at PATH)", "... refused
// the connection") or the response is malformed or late (then timed_out() is true).
ControlReply control_request(const std::string& socket_path, std::string_view request_line,
                             int timeout_ms = 5000);

// Splits a request line into words (runs of spaces and tabs separate them).
std::vector<std::string> split_words(std::string_view line);

}  // namespace ltp::daemon
