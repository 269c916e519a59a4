#pragma once
// gridlight serve: an HTTP + WebSocket server (Boost.Beast) that serves the
// page (embedded at build time) and gives every WebSocket client its own
// Exploration over one shared Device. Only the embedded page is served over
// HTTP; files are read only through the protocol, inside the data root.
#include <functional>
#include <memory>
#include <string>

#include "gridlight/device.h"
#include "gridlight/scene.h"
#include "server/exploration.h"

namespace gridlight::server {

struct ServeOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;            // 0: any free port (see Server::port)
  std::string token;          // when non-empty every request must carry it
  std::string data_root = ".";
  DeviceOptions device;
  ExplorationOptions exploration;
  std::function<void(const std::string&)> log;  // one line per event; null: quiet
};

// Whether `address` is a loopback address (127.0.0.0/8, ::1, "localhost").
bool is_loopback(const std::string& address);
// A random token of 32 hex digits (from /dev/urandom).
std::string random_token();

class Server {
 public:
  // Opens the device, checks the data root, binds and listens; `initial`
  // (may be null) is loaded into every new tab. Throws InputError (bind
  // address, port in use, data root, a scene outside it) or DeviceError.
  Server(const ServeOptions& options, const Scene* initial);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;
  std::string url() const;  // what to open, token included

  void start();  // network threads in the background
  void wait();   // until stop() (from any thread, or a signal handler's thread)
  // Stops accepting, closes every connection, cancels every tab's work and
  // waits for the workers to end.
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gridlight::server
