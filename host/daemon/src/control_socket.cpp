#include "ltp/daemon/control_socket.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "ltp/daemon/cycle_clock.hpp"

namespace ltp::daemon {
namespace {

sockaddr_un make_address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    throw ControlError("control socket path '" + path + "' is empty or longer than " +
                       std::to_string(sizeof addr.sun_path - 1) + " bytes");
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return addr;
}

// Whether a daemon answers on the path (connect succeeds).
bool someone_listens(const sockaddr_un& addr) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

bool starts_with(std::string_view s, std::string_view p) {
  return s.substr(0, p.size()) == p;
}

}  // namespace

std::string default_socket_path() {
  if (const char* s = std::getenv("LTPD_SOCKET"); s && *s) return s;
  if (const char* r = std::getenv("XDG_RUNTIME_DIR"); r && *r) return std::string(r) + "/ltpd.sock";
  if (::geteuid() == 0) return "/run/ltpd/ltpd.sock";
  // Not a name in the shared folder itself, which anyone could take first: a folder of ours
  // in it (created 0700 by ltpd, refused if someone else's).
  return "/tmp/ltpd-" + std::to_string(::geteuid()) + "/ltpd.sock";
}

bool trusted_server(uid_t server_uid, uid_t my_uid, uid_t folder_owner, mode_t folder_mode) {
  if (server_uid == my_uid || server_uid == 0) return true;
  // A daemon's own user (a service account): trusted where it owns the socket's folder and
  // nobody else can write there, so nobody else could have put the socket there.
  return server_uid == folder_owner && (folder_mode & (S_IWGRP | S_IWOTH)) == 0;
}

void prepare_socket_folder(const std::string& socket_path) {
  const std::string folder = socket_path.substr(
      0, socket_path.find_last_of('/') == std::string::npos ? 0 : socket_path.find_last_of('/'));
  if (folder.empty()) return;  // the working folder: the user's choice
  struct stat st {};
  if (::lstat(folder.c_str(), &st) != 0) {
    if (errno != ENOENT)
      throw ControlError("control socket folder '" + folder + "': " + std::strerror(errno));
    if (::mkdir(folder.c_str(), 0700) != 0 && errno != EEXIST) {
      throw ControlError("cannot create the control socket folder '" + folder +
                         "': " + std::strerror(errno));
    }
    if (::lstat(folder.c_str(), &st) != 0)
      throw ControlError("control socket folder '" + folder + "': " + std::strerror(errno));
  }
  if (!S_ISDIR(st.st_mode))
    throw ControlError("control socket folder '" + folder +
                       "' is not a folder (a link?); not using it");
  const bool shared = (st.st_mode & (S_IWGRP | S_IWOTH)) != 0;
  if (st.st_uid != ::geteuid() && st.st_uid != 0) {
    throw ControlError("control socket folder '" + folder + "' belongs to uid " +
                       std::to_string(st.st_uid) +
                       ", not to this user or root: someone may have taken it first; not using it");
  }
  if (shared && (st.st_mode & S_ISVTX) == 0) {
    throw ControlError("control socket folder '" + folder +
                       "' is writable by others without the sticky bit: anyone could "
                       "replace the socket; not using it");
  }
}

std::string response_ok(std::string_view data_lines, std::string_view text) {
  std::string r;
  std::size_t pos = 0;
  while (pos < data_lines.size()) {
    std::size_t end = data_lines.find('\n', pos);
    if (end == std::string_view::npos) end = data_lines.size();
    std::string_view line = data_lines.substr(pos, end - pos);
    if (starts_with(line, "ok") || starts_with(line, "error ")) r += ' ';
    r.append(line);
    r += '\n';
    pos = end + 1;
  }
  r += "ok";
  if (!text.empty()) {
    r += ' ';
    r.append(text);
  }
  r += '\n';
  return r;
}

std::string response_error(std::string_view kind, std::string_view message) {
  std::string r = "error ";
  r.append(kind);
  r += ' ';
  for (char c : message) r += (c == '\n') ? ' ' : c;
  r += '\n';
  return r;
}

std::vector<std::string> split_words(std::string_view line) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) words.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

ControlServer::ControlServer(const std::string& path, ControlLimits limits)
    : path_(path), limits_(limits) {
  prepare_socket_folder(path);
  if (limits_.max_clients < 1 || limits_.requests_per_poll < 1)
    throw ControlError("control limits: at least one client and one request per poll");
  const sockaddr_un addr = make_address(path);
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode))
      throw ControlError("'" + path + "' exists and is not a socket; not replacing it");
    if (st.st_uid != ::geteuid() && st.st_uid != 0) {
      throw ControlError(
          "'" + path + "' is a socket of uid " + std::to_string(st.st_uid) +
          " (not this user): someone took the control socket's name first; not replacing it");
    }
    if (someone_listens(addr))
      throw ControlError("another ltpd is already running on '" + path + "'");
    ::unlink(path.c_str());  // stale: its daemon died
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw ControlError(std::string("socket(AF_UNIX): ") + std::strerror(errno));
  const mode_t old_mask = ::umask(0117);  // socket file mode 0660: the owner and its group
  const int b = ::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int bind_errno = errno;
  ::umask(old_mask);
  if (b != 0 || ::listen(listen_fd_, static_cast<int>(limits_.max_clients)) != 0) {
    const int err = b != 0 ? bind_errno : errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw ControlError("cannot listen on '" + path + "': " + std::strerror(err));
  }
}

ControlServer::~ControlServer() {
  for (auto& c : clients_) ::close(c.fd);
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    ::unlink(path_.c_str());
  }
}

void ControlServer::flush(Client& c) {
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      c.last_active_ns = monotonic_ns();
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    c.out.clear();  // the client went away
    c.closing = true;
    return;
  }
}

int ControlServer::poll(const Handler& handler) {
  return poll(
      DeferringHandler([&handler](RequestId, std::string_view line) -> std::optional<std::string> {
        return handler(line);
      }));
}

void ControlServer::accept_new(int64_t now_ns) {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) break;
    if (clients_.size() >= limits_.max_clients) {
      // Make room: the connection that made no progress (sent us nothing, took nothing of its
      // answers) for the longest goes, unless it waits for a deferred answer.
      std::size_t victim = clients_.size();
      for (std::size_t i = 0; i < clients_.size(); ++i) {
        const Client& c = clients_[i];
        if (c.closing || c.waiting != 0) continue;
        if (victim == clients_.size() || c.last_active_ns < clients_[victim].last_active_ns)
          victim = i;
      }
      if (victim == clients_.size()) {
        const std::string busy =
            response_error("failed", "too many control clients, all busy; try again");
        (void)::send(fd, busy.data(), busy.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
        ::close(fd);
        ++dropped_.refused;
        continue;
      }
      Client& v = clients_[victim];
      const std::string bye =
          response_error("failed", "closed to make room for a new control client");
      (void)::send(v.fd, bye.data(), bye.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      ::close(v.fd);
      clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(victim));
      ++dropped_.evicted;
    }
    Client c;
    c.fd = fd;
    c.last_active_ns = now_ns;
    clients_.push_back(std::move(c));
  }
}

void ControlServer::read_from(Client& c, int64_t now_ns) {
  char buf[1024];
  // Reads until the socket is empty or enough is buffered; a client that sends more while it
  // waits for an answer, or while its output is unsent, is left in the kernel's buffer (it
  // cannot grow ours).
  while (!c.eof && c.out.empty() && c.in.size() <= 4 * kMaxLineBytes) {
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      c.in.append(buf, static_cast<std::size_t>(n));
      c.last_active_ns = now_ns;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) c.eof = true;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) c.eof = true;
    break;
  }
}

int ControlServer::poll(const DeferringHandler& handler) {
  const int64_t now = monotonic_ns();
  accept_new(now);
  int handled = 0;
  const std::size_t n = clients_.size();
  const std::size_t first = n == 0 ? 0 : next_turn_ % n;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t index = (first + k) % n;
    Client& c = clients_[index];
    read_from(c, now);
    // One request per client per poll, and no more than requests_per_poll in all: the rest
    // wait for their turn in the next poll.
    std::size_t nl;
    if (!c.closing && c.waiting == 0 && c.out.empty() && handled < limits_.requests_per_poll &&
        (nl = c.in.find('\n')) != std::string::npos) {
      std::string line = c.in.substr(0, nl);
      c.in.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.size() > kMaxLineBytes) {
        c.out += response_error(
            "usage", "request line longer than " + std::to_string(kMaxLineBytes) + " bytes");
        c.closing = true;
      } else {
        const RequestId id = ++next_id_;
        std::optional<std::string> response = handler(id, line);
        ++handled;
        next_turn_ = index + 1;
        if (response) {
          c.out += *response;
        } else {
          c.waiting = id;
        }
      }
    }
    const bool has_line = c.in.find('\n') != std::string::npos;
    if (!c.closing && c.waiting == 0 && !has_line && c.in.size() > kMaxLineBytes) {
      c.out += response_error(
          "usage", "request line longer than " + std::to_string(kMaxLineBytes) + " bytes");
      c.closing = true;
    }
    flush(c);
    if (c.out.size() > limits_.max_output_bytes) {  // it writes and does not read
      c.out.clear();
      c.closing = true;
      ++dropped_.output_overflow;
    }
    // Done with a client that sent everything once all it asked is answered and written.
    if (c.eof && c.out.empty() && c.waiting == 0 && !has_line) c.closing = true;
    // Idle: nothing received from it and nothing of its answers taken for idle_timeout_ms
    // (a reader that stopped reading counts too), and no deferred answer due.
    if (!c.closing && c.waiting == 0 &&
        now - c.last_active_ns > limits_.idle_timeout_ms * 1000000) {
      const std::string bye = response_error(
          "failed", "idle for " + std::to_string(limits_.idle_timeout_ms / 1000) + " s; closed");
      (void)::send(c.fd, bye.data(), bye.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      c.out.clear();  // what it did not take in all that time, it will not
      c.closing = true;
      ++dropped_.idle;
    }
  }
  drop_finished();
  return handled;
}

bool ControlServer::answer(RequestId id, std::string_view response) {
  if (id == 0) return false;
  for (auto& c : clients_) {
    if (c.waiting != id) continue;
    c.waiting = 0;
    if (c.closing) return false;        // its socket failed meanwhile
    c.last_active_ns = monotonic_ns();  // the idle time counts from its answer
    c.out.append(response);
    flush(c);
    return true;
  }
  return false;
}

void ControlServer::flush_all() {
  for (auto& c : clients_) flush(c);
  drop_finished();
}

std::size_t ControlServer::deferred() const {
  std::size_t n = 0;
  for (const auto& c : clients_) n += c.waiting != 0 ? 1 : 0;
  return n;
}

void ControlServer::drop_finished() {
  for (std::size_t i = clients_.size(); i-- > 0;) {
    if (clients_[i].closing && clients_[i].out.empty()) {
      ::close(clients_[i].fd);
      clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
    }
  }
}

ControlReply control_request(const std::string& socket_path, std::string_view request_line,
                             int timeout_ms) {
  const sockaddr_un addr = make_address(socket_path);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ControlError(std::string("socket(AF_UNIX): ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    if (err == ENOENT)
      throw ControlError("ltpd is not running (no control socket at " + socket_path + ")");
    if (err == ECONNREFUSED)
      throw ControlError("ltpd is not running (" + socket_path +
                         " refused the connection: a stale socket)");
    if (err == EACCES)
      throw ControlError("no permission to use " + socket_path + " (join the daemon's group)");
    throw ControlError("cannot connect to " + socket_path + ": " + std::strerror(err));
  }
  // Who serves it: not trusted unless it is us, root, or the owner of a folder only it can
  // write (another user could have started an impostor on the name first).
  ucred peer{};
  socklen_t peer_len = sizeof peer;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &peer, &peer_len) != 0) {
    throw ControlError("cannot tell who serves " + socket_path + ": " + std::strerror(errno));
  }
  const std::string folder = socket_path.find('/') == std::string::npos
                                 ? "."
                                 : socket_path.substr(0, socket_path.find_last_of('/'));
  struct stat folder_st {};
  const bool have_folder = ::stat(folder.empty() ? "/" : folder.c_str(), &folder_st) == 0;
  if (!trusted_server(peer.uid, ::geteuid(),
                      have_folder ? folder_st.st_uid : static_cast<uid_t>(-1),
                      have_folder ? folder_st.st_mode : 0777)) {
    throw ControlError("the control socket " + socket_path + " is served by uid " +
                       std::to_string(peer.uid) + " (pid " + std::to_string(peer.pid) +
                       "), not by you, root or the owner of its folder: not trusting it");
  }
  std::string request(request_line);
  if (request.find('\n') != std::string::npos) throw ControlError("a request is one line");
  request += '\n';
  std::size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw ControlError(std::string("sending to ltpd: ") + std::strerror(errno));
    sent += static_cast<std::size_t>(n);
  }
  const int64_t give_up_ns = monotonic_ns() + static_cast<int64_t>(timeout_ms) * 1000000;
  ControlReply reply;
  std::string in;
  for (;;) {
    std::size_t nl;
    while ((nl = in.find('\n')) != std::string::npos) {
      std::string line = in.substr(0, nl);
      in.erase(0, nl + 1);
      if (line == "ok" || starts_with(line, "ok ")) {
        reply.ok = true;
        reply.text = line.size() > 3 ? line.substr(3) : "";
        return reply;
      }
      if (starts_with(line, "error ")) {
        const std::string rest = line.substr(6);
        const std::size_t sp = rest.find(' ');
        reply.kind = rest.substr(0, sp);
        reply.text = sp == std::string::npos ? "" : rest.substr(sp + 1);
        return reply;
      }
      if (!line.empty() && line[0] == ' ' &&
          (starts_with(line.substr(1), "ok") || starts_with(line.substr(1), "error "))) {
        line.erase(0, 1);
      }
      reply.data_lines.push_back(std::move(line));
    }
    const int64_t left_ms = (give_up_ns - monotonic_ns()) / 1000000;
    if (left_ms <= 0)
      throw ControlError("ltpd did not answer within " + std::to_string(timeout_ms) + " ms", true);
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left_ms));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw ControlError("ltpd closed the connection before answering");
    in.append(buf, static_cast<std::size_t>(n));
  }
}

}  // namespace ltp::daemon
