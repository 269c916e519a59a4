#include "server/server.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <list>
#include <optional>
#include <mutex>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "gridlight/error.h"
#include "server/scene_view.h"
#include "server/web_assets.h"

namespace gridlight::server {
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

// Beast refuses (and closes with 1009) WebSocket messages over this; below
// it, Exploration refuses messages over ExplorationOptions::max_message_bytes
// with an error the page shows, and the connection stays open.
constexpr size_t kWebSocketReadMax = size_t(8) << 20;

// Constant-time comparison of a presented token with the server's.
bool same_token(const std::string& given, const std::string& token) {
  if (given.size() != token.size()) return false;
  unsigned char d = 0;
  for (size_t i = 0; i < token.size(); ++i) d |= static_cast<unsigned char>(given[i] ^ token[i]);
  return d == 0;
}

// The value of `name` in a query string or a Cookie header ("a=1&b=2",
// "a=1; b=2"); no percent-decoding (tokens are hex).
std::string find_pair(beast::string_view text, beast::string_view name, char separator) {
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find(separator, pos);
    if (end == beast::string_view::npos) end = text.size();
    beast::string_view part = text.substr(pos, end - pos);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    const size_t eq = part.find('=');
    if (eq != beast::string_view::npos && part.substr(0, eq) == name) return std::string(part.substr(eq + 1));
    pos = end + 1;
  }
  return "";
}

}  // namespace

bool is_loopback(const std::string& address) {
  if (address == "localhost") return true;
  boost::system::error_code ec;
  const net::ip::address a = net::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

std::string random_token() {
  unsigned char bytes[16] = {};
  FILE* f = std::fopen("/dev/urandom", "rb");
  if (!f || std::fread(bytes, 1, sizeof bytes, f) != sizeof bytes) {
    if (f) std::fclose(f);
    throw InputError("cannot read /dev/urandom to make a token; give --token");
  }
  std::fclose(f);
  static const char* hex = "0123456789abcdef";
  std::string t;
  for (unsigned char b : bytes) {
    t.push_back(hex[b >> 4]);
    t.push_back(hex[b & 15]);
  }
  return t;
}

class WsSession;

struct Server::Impl {
  ServeOptions options;
  std::unique_ptr<Scene> initial;
  DataRoot root;
  std::unique_ptr<Device> device;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::vector<std::thread> threads;

  std::mutex m;
  std::condition_variable cv;
  int workers = 0;
  bool stopping = false, stopped = false;
  std::list<std::weak_ptr<WsSession>> sessions;

  Impl(const ServeOptions& o, const Scene* scene) : options(o), root(o.data_root) {
    if (scene) initial = std::make_unique<Scene>(*scene);
  }

  void log(const std::string& line) {
    if (options.log) options.log(line);
  }

  // Whether the request carries the token (query, cookie or bearer header).
  bool authorized(const http::request<http::string_body>& req) const {
    if (options.token.empty()) return true;
    const beast::string_view target = req.target();
    const size_t q = target.find('?');
    if (q != beast::string_view::npos && same_token(find_pair(target.substr(q + 1), "token", '&'), options.token))
      return true;
    const auto cookie = req.find(http::field::cookie);
    if (cookie != req.end() && same_token(find_pair(cookie->value(), "gridlight_token", ';'), options.token))
      return true;
    const auto auth = req.find(http::field::authorization);
    if (auth != req.end()) {
      const beast::string_view v = auth->value();
      if (v.size() > 7 && v.substr(0, 7) == "Bearer " && same_token(std::string(v.substr(7)), options.token))
        return true;
    }
    return false;
  }

  // A browser's WebSocket must come from this server's own page.
  static bool same_origin(const http::request<http::string_body>& req) {
    const auto origin = req.find(http::field::origin);
    if (origin == req.end()) return true;  // not a browser
    const auto host = req.find(http::field::host);
    if (host == req.end()) return false;
    const std::string o(origin->value());
    return o == "http://" + std::string(host->value()) || o == "https://" + std::string(host->value());
  }

  void accept();
  void worker_ended() {
    std::lock_guard<std::mutex> lock(m);
    --workers;
    cv.notify_all();
  }
};

namespace {

http::response<http::string_body> text_response(const http::request<http::string_body>& req, http::status status,
                                                const std::string& body) {
  http::response<http::string_body> res{status, req.version()};
  res.set(http::field::server, "gridlight");
  res.set(http::field::content_type, "text/plain; charset=utf-8");
  res.keep_alive(req.keep_alive());
  res.body() = body;
  res.prepare_payload();
  return res;
}

}  // namespace

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Server::Impl& server) : ws_(std::move(socket)), server_(server) {}

  void run(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kWebSocketReadMax);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  // From any thread.
  void shut() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      if (self->exploration_) self->exploration_->close();
      if (self->closed_) return;
      self->closed_ = true;
      beast::error_code ec;
      beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
      beast::get_lowest_layer(self->ws_).close();
    });
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return;
    {
      std::lock_guard<std::mutex> lock(server_.m);
      if (server_.stopping) return;
      ++server_.workers;
    }
    std::weak_ptr<WsSession> weak = weak_from_this();
    auto executor = ws_.get_executor();
    SendFn send = [weak, executor](Outgoing o) {
      net::post(executor, [weak, o = std::move(o)]() mutable {
        if (auto s = weak.lock()) s->push(std::move(o));
      });
    };
    Server::Impl* impl = &server_;
    exploration_ = Exploration::start(*server_.device, server_.root, server_.options.exploration,
                                      server_.initial.get(), std::move(send), [impl] { impl->worker_ended(); });
    server_.log("client connected");
    do_read();
  }

  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == websocket::error::message_too_big) server_.log("client sent a message over 8 MiB: closed");
      exploration_->close();
      closed_ = true;
      server_.log("client disconnected");
      return;
    }
    if (!ws_.got_text()) {
      buffer_.consume(buffer_.size());
      push(Outgoing{false, R"({"type":"error","request":"message","message":"binary messages are not part of the protocol; send JSON text"})"});
    } else {
      const std::string text = beast::buffers_to_string(buffer_.data());
      buffer_.consume(buffer_.size());
      exploration_->on_message(text);
    }
    do_read();
  }

  void push(Outgoing o) {
    if (closed_) return;
    queue_.push_back(std::move(o));
    if (!writing_) do_write();
  }

  void do_write() {
    writing_ = true;
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(queue_.front().data),
                    [self = shared_from_this()](beast::error_code ec, size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    queue_.pop_front();
    if (ec) {
      closed_ = true;
      queue_.clear();
      if (exploration_) exploration_->close();
      return;
    }
    if (!queue_.empty()) do_write();
    else writing_ = false;
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server::Impl& server_;
  beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;
  bool writing_ = false, closed_ = false;
  std::shared_ptr<Exploration> exploration_;
};

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Server::Impl& server) : stream_(std::move(socket)), server_(server) {}
  void run() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->do_read(); });
  }

 private:
  void do_read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == net::error::operation_aborted) {
      return close();
    }
    if (ec) {
      // A request Beast cannot parse: answer 400 and close.
      http::request<http::string_body> dummy;
      auto res = text_response(dummy, http::status::bad_request, "bad request: " + ec.message() + "\n");
      res.keep_alive(false);
      return send(std::move(res));
    }
    http::request<http::string_body> req = parser_->release();
    const beast::string_view target = req.target();
    const std::string path(target.substr(0, target.find('?')));
    if (websocket::is_upgrade(req)) {
      if (path != "/ws") return send(text_response(req, http::status::not_found, "no WebSocket at " + path + "\n"));
      if (!server_.authorized(req))
        return send(text_response(req, http::status::unauthorized, "this server needs its token\n"));
      if (!Server::Impl::same_origin(req))
        return send(text_response(req, http::status::forbidden, "WebSocket from another origin refused\n"));
      auto ws = std::make_shared<WsSession>(stream_.release_socket(), server_);
      {
        std::lock_guard<std::mutex> lock(server_.m);
        if (server_.stopping) return;
        server_.sessions.remove_if([](const std::weak_ptr<WsSession>& w) { return w.expired(); });
        server_.sessions.push_back(ws);
      }
      ws->run(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return send(text_response(req, http::status::method_not_allowed, "only GET\n"));
    if (!server_.authorized(req))
      return send(text_response(req, http::status::unauthorized,
                                "this server needs its token: open the URL gridlight serve printed (it ends in "
                                "?token=...)\n"));
    const WebAsset* asset = find_web_asset(path == "/" ? "/index.html" : path);
    if (!asset) return send(text_response(req, http::status::not_found, "not found: " + path + "\n"));
    http::response<http::string_body> res{http::status::ok, req.version()};
    res.set(http::field::server, "gridlight");
    res.set(http::field::content_type, asset->mime);
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Content-Security-Policy",
            "default-src 'self'; img-src 'self' blob: data:; connect-src 'self' ws: wss:");
    if (!server_.options.token.empty())
      res.set(http::field::set_cookie, "gridlight_token=" + server_.options.token + "; Path=/; HttpOnly; SameSite=Strict");
    res.keep_alive(req.keep_alive());
    if (req.method() == http::verb::get) res.body().assign(asset->data, asset->size);
    res.prepare_payload();
    if (req.method() == http::verb::head) res.content_length(asset->size);
    send(std::move(res));
  }

  void send(http::response<http::string_body>&& res) {
    auto sp = std::make_shared<http::response<http::string_body>>(std::move(res));
    http::async_write(stream_, *sp, [self = shared_from_this(), sp](beast::error_code ec, size_t) {
      if (ec || !sp->keep_alive()) return self->close();
      self->do_read();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  Server::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

void Server::Impl::accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == net::error::operation_aborted) return;
    } else {
      // Frames are written as soon as they are encoded: no Nagle delay.
      beast::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      std::make_shared<HttpSession>(std::move(socket), *this)->run();
    }
    {
      std::lock_guard<std::mutex> lock(m);
      if (stopping) return;
    }
    accept();
  });
}

Server::Server(const ServeOptions& options, const Scene* initial) : impl_(std::make_unique<Impl>(options, initial)) {
  Impl& s = *impl_;
  if (!is_loopback(options.bind) && options.token.empty())
    throw InputError("--bind " + options.bind + ": binding beyond loopback needs a token (--token T)");
  boost::system::error_code ec;
  const net::ip::address address =
      net::ip::make_address(options.bind == "localhost" ? std::string("127.0.0.1") : options.bind, ec);
  if (ec) throw InputError("--bind '" + options.bind + "': not an IP address");
  if (options.port < 0 || options.port > 65535) throw InputError("--port " + std::to_string(options.port) + ": out of range");
  if (s.initial) check_scene_paths(s.root, *s.initial);
  s.device = std::make_unique<Device>(options.device);
  const tcp::endpoint endpoint{address, static_cast<unsigned short>(options.port)};
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw InputError("cannot listen on " + options.bind + ":" + std::to_string(options.port) + " (" + ec.message() +
                     ")");
}

Server::~Server() { stop(); }

int Server::port() const { return impl_->acceptor.local_endpoint().port(); }

std::string Server::url() const {
  std::string host = impl_->options.bind;
  if (host == "0.0.0.0" || host == "::") host = "localhost";
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  std::string u = "http://" + host + ":" + std::to_string(port()) + "/";
  if (!impl_->options.token.empty()) u += "?token=" + impl_->options.token;
  return u;
}

void Server::start() {
  Impl& s = *impl_;
  s.accept();
  for (int i = 0; i < 2; ++i) s.threads.emplace_back([&s] { s.ioc.run(); });
}

void Server::wait() {
  Impl& s = *impl_;
  std::unique_lock<std::mutex> lock(s.m);
  s.cv.wait(lock, [&] { return s.stopped; });
}

void Server::stop() {
  Impl& s = *impl_;
  std::list<std::weak_ptr<WsSession>> sessions;
  {
    std::lock_guard<std::mutex> lock(s.m);
    if (s.stopping) return;
    s.stopping = true;
    sessions.swap(s.sessions);
  }
  net::post(s.acceptor.get_executor(), [&s] {
    beast::error_code ec;
    s.acceptor.close(ec);
  });
  for (auto& w : sessions)
    if (auto ws = w.lock()) ws->shut();
  {
    // Every tab's worker ends once its job at hand is cancelled.
    std::unique_lock<std::mutex> lock(s.m);
    s.cv.wait(lock, [&] { return s.workers == 0; });
  }
  s.ioc.stop();
  for (std::thread& t : s.threads)
    if (t.joinable()) t.join();
  s.threads.clear();
  {
    std::lock_guard<std::mutex> lock(s.m);
    s.stopped = true;
  }
  s.cv.notify_all();
}

}  // namespace gridlight::server
