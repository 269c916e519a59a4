#pragma once
// One browser tab's exploration: its scene, its data and its renderer, and
// the protocol it speaks (docs/serve.md). Messages arrive as JSON text on
// the network thread; loading, rendering and encoding run on the tab's own
// worker thread, so a slow frame never holds up another tab or the network.
// Render requests are latest-wins: a new one replaces any still queued.
//
// Everything the tab sends back goes through the SendFn: text messages are
// JSON objects; binary messages carry a header and a payload (a PNG frame, an
// exported file) as [4-byte little-endian header length][header JSON][bytes].
#include <functional>
#include <memory>
#include <string>

#include "gridlight/device.h"
#include "gridlight/renderer.h"
#include "gridlight/scene.h"
#include "server/data_root.h"

namespace gridlight::server {

struct Outgoing {
  bool binary = false;
  std::string data;
};
using SendFn = std::function<void(Outgoing)>;

struct ExplorationOptions {
  RenderOptions render;
  size_t max_message_bytes = size_t(1) << 20;  // larger client messages are refused
  int max_image_pixels = 4096 * 4096;          // image.width x image.height a tab may ask for
};

class Exploration {
 public:
  // `initial`: the scene to load when the tab opens (nullptr: none). The
  // device and root must outlive every worker (Server waits for them).
  static std::shared_ptr<Exploration> start(Device& device, const DataRoot& root, const ExplorationOptions& options,
                                            const Scene* initial, SendFn send, std::function<void()> on_worker_exit);
  ~Exploration();

  // A text message from the client; never throws (errors go back as
  // {"type": "error"} messages).
  void on_message(const std::string& text);
  // The client is gone: cancel what runs, drop what is queued, let the
  // worker end. No message is sent after this.
  void close();

  struct State;  // internal

 private:
  explicit Exploration(std::shared_ptr<State> state) : state_(std::move(state)) {}
  std::shared_ptr<State> state_;
};

// The header + payload framing of binary messages.
std::string frame_binary(const std::string& header_json, const std::string& payload);

}  // namespace gridlight::server
