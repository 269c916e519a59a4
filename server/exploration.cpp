#include "server/exploration.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <new>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "gridlight/camera.h"
#include "gridlight/dataset.h"
#include "gridlight/describe.h"
#include "gridlight/error.h"
#include "gridlight/image.h"
#include "gridlight/output.h"
#include "server/scene_view.h"

namespace gridlight::server {
namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string frame_binary(const std::string& header_json, const std::string& payload) {
  std::string out;
  out.reserve(4 + header_json.size() + payload.size());
  const uint32_t n = uint32_t(header_json.size());
  for (int b = 0; b < 4; ++b) out.push_back(char((n >> (8 * b)) & 0xff));
  out += header_json;
  out += payload;
  return out;
}

namespace {

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The message types a client may send, and the keys each may carry.
const std::vector<std::pair<std::string, std::vector<std::string>>> kMessages = {
    {"list", {"type", "path"}},
    {"demo", {"type"}},
    {"open", {"type", "grid", "solution", "scalar", "format", "colormap"}},
    {"load_scene", {"type", "path", "text"}},
    {"render", {"type", "id", "scene", "preview"}},
    {"cancel", {"type"}},
    {"export", {"type", "id", "scene", "format"}},
    {"save_scene", {"type", "path", "scene"}},
};

// Checks the message's shape; returns its type. InputError otherwise.
std::string check_message(const json& m) {
  if (!m.is_object()) throw InputError("a message must be a JSON object");
  const auto t = m.find("type");
  if (t == m.end() || !t->is_string()) throw InputError("a message needs a \"type\" string");
  const std::string type = t->get<std::string>();
  for (const auto& [name, keys] : kMessages) {
    if (name != type) continue;
    for (auto it = m.begin(); it != m.end(); ++it)
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end())
        throw InputError("message '" + type + "': unknown field '" + it.key() + "'");
    return type;
  }
  throw InputError("unknown message type '" + type + "'");
}

std::string string_field(const json& m, const char* key, const std::string& fallback = "") {
  const auto it = m.find(key);
  if (it == m.end() || it->is_null()) return fallback;
  if (!it->is_string()) throw InputError(std::string("field '") + key + "' must be a string");
  return it->get<std::string>();
}

int64_t id_field(const json& m) {
  const auto it = m.find("id");
  if (it == m.end()) return 0;
  if (!it->is_number_integer()) throw InputError("field 'id' must be an integer");
  return it->get<int64_t>();
}

}  // namespace

struct Exploration::State {
  Device& device;
  const DataRoot& root;
  ExplorationOptions options;
  SendFn send_fn;
  std::function<void()> on_worker_exit;

  std::mutex m;
  std::condition_variable cv;
  std::deque<json> jobs;
  bool closed = false;
  std::atomic<bool> cancel{false}, gone{false};

  // Worker thread only.
  SceneView view;

  State(Device& d, const DataRoot& r, const ExplorationOptions& o, SendFn s, std::function<void()> exit)
      : device(d), root(r), options(o), send_fn(std::move(s)), on_worker_exit(std::move(exit)), view(d, r, o) {}

  void send(const json& message) {
    if (!gone) send_fn(Outgoing{false, message.dump()});
  }
  void send_binary(const json& header, const std::string& payload) {
    if (!gone) send_fn(Outgoing{true, frame_binary(header.dump(), payload)});
  }
  void send_error(const std::string& request, int64_t id, const std::string& message) {
    json e = {{"type", "error"}, {"request", request}, {"message", message}};
    if (id) e["id"] = id;
    send(e);
  }

  void enqueue(json job) {
    std::lock_guard<std::mutex> lock(m);
    if (closed) return;
    const std::string type = job["type"];
    if (type == "render") {
      // Latest wins: a queued render is superseded by this one.
      for (auto it = jobs.begin(); it != jobs.end();) {
        if ((*it)["type"] == "render") {
          send({{"type", "superseded"}, {"id", (*it).value("id", int64_t(0))}});
          it = jobs.erase(it);
        } else {
          ++it;
        }
      }
    }
    jobs.push_back(std::move(job));
    cv.notify_one();
  }

  void cancel_all() {
    std::lock_guard<std::mutex> lock(m);
    for (const json& j : jobs)
      if (j["type"] == "render" || j["type"] == "export")
        send({{"type", "cancelled"}, {"id", j.value("id", int64_t(0))}});
    jobs.erase(std::remove_if(jobs.begin(), jobs.end(),
                              [](const json& j) { return j["type"] == "render" || j["type"] == "export"; }),
               jobs.end());
    cancel = true;
  }

  void run() {
    for (;;) {
      json job;
      {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return closed || !jobs.empty(); });
        if (closed) break;
        job = std::move(jobs.front());
        jobs.pop_front();
        cancel = false;
      }
      handle(job);
      keep_lists_while_idle();
    }
    view.release();
  }

  // The two-phase first pass for the frame just shown, while nothing else is
  // asked for: any new job (or a cancel) stops it.
  void keep_lists_while_idle() {
    {
      std::lock_guard<std::mutex> lock(m);
      if (closed || !jobs.empty()) return;
    }
    try {
      view.keep_lists([this](double) {
        std::lock_guard<std::mutex> lock(m);
        return !closed && !cancel && jobs.empty();
      });
    } catch (const Cancelled&) {
    } catch (const std::exception& e) {
      send_error("keep_lists", 0, e.what());
    }
  }

  ProgressFn progress_for(int64_t id) {
    auto last = std::make_shared<Clock::time_point>(Clock::now());
    return [this, id, last](double f) {
      if (cancel || gone) return false;
      if (ms_since(*last) > 150) {
        *last = Clock::now();
        send({{"type", "progress"}, {"id", id}, {"fraction", f}});
      }
      return true;
    };
  }

  void handle(const json& job) {
    const std::string type = job["type"];
    const int64_t id = job.value("id", int64_t(0));
    try {
      if (type == "initial") {
        send(view.load_initial());
      } else if (type == "demo") {
        send(view.load_demo());
      } else if (type == "open") {
        send(view.open_files(string_field(job, "grid"), string_field(job, "solution"), string_field(job, "scalar"),
                             string_field(job, "format", "auto"), string_field(job, "colormap", "Cool to Warm")));
      } else if (type == "load_scene") {
        if (job.contains("text"))
          send(view.load_scene_text(string_field(job, "text"), "the uploaded scene"));
        else
          send(view.load_scene_file(string_field(job, "path")));
      } else if (type == "render") {
        const auto t0 = Clock::now();
        SceneView::Frame f = view.render(job.at("scene"), job.value("preview", false), progress_for(id));
        const auto t1 = Clock::now();
        const std::vector<unsigned char> png = encode_png(f.image, f.background);
        json header = f.header;
        header["type"] = "frame";
        header["id"] = id;
        header["timing"] = {{"render_ms", std::chrono::duration<double, std::milli>(t1 - t0).count()},
                            {"encode_ms", ms_since(t1)},
                            {"png_bytes", png.size()},
                            {"raw_bytes", size_t(f.image.width) * size_t(f.image.height) * 3}};
        send_binary(header, std::string(png.begin(), png.end()));
      } else if (type == "export") {
        const std::string format = string_field(job, "format", "png");
        if (format != "png" && format != "exr") throw InputError("export format must be \"png\" or \"exr\"");
        SceneView::Frame f = view.render(job.at("scene"), false, progress_for(id));
        const std::vector<unsigned char> bytes = format == "png" ? encode_png(f.image, f.background) : encode_exr(f.image);
        json header = {{"type", "file"},
                       {"id", id},
                       {"name", "gridlight." + format},
                       {"mime", format == "png" ? "image/png" : "image/x-exr"}};
        send_binary(header, std::string(bytes.begin(), bytes.end()));
      } else if (type == "save_scene") {
        send(view.save_scene(string_field(job, "path"), job.at("scene")));
      }
    } catch (const Cancelled&) {
      send({{"type", "cancelled"}, {"id", id}});
    } catch (const InputError& e) {
      send_error(type, id, e.what());
    } catch (const DeviceError& e) {
      send_error(type, id, std::string("device: ") + e.what());
    } catch (const std::bad_alloc&) {
      send_error(type, id, "out of host memory");
    } catch (const json::exception& e) {
      send_error(type, id, std::string("malformed request: ") + e.what());
    } catch (const std::exception& e) {
      send_error(type, id, std::string("internal error: ") + e.what());
    }
  }
};

std::shared_ptr<Exploration> Exploration::start(Device& device, const DataRoot& root,
                                                const ExplorationOptions& options, const Scene* initial, SendFn send,
                                                std::function<void()> on_worker_exit) {
  auto state = std::make_shared<State>(device, root, options, std::move(send), std::move(on_worker_exit));
  json hello = {{"type", "hello"},
                {"version", "0.1.0"},
                {"device", device.describe()},
                {"data_root", fs::path(root.path()).filename().string()},
                {"colormaps", colormap_names()},
                {"max_image_pixels", options.max_image_pixels}};
  state->send(hello);
  if (initial) state->view.set_initial(*initial);
  if (initial) state->enqueue({{"type", "initial"}});
  // The worker holds the state; it ends when the tab closes and the job at
  // hand returns (cancelled through the progress callback).
  std::thread([state]() mutable {
    try {
      state->run();
    } catch (...) {
    }
    auto exit = std::move(state->on_worker_exit);
    state->view.release();
    // Drop this thread's hold on the state before saying it ended: once
    // the server hears of the end it may destroy the io_context, and the
    // state's send function holds one of its strands (AddressSanitizer
    // found the use after free).
    state.reset();
    if (exit) exit();
  }).detach();
  return std::shared_ptr<Exploration>(new Exploration(state));
}

Exploration::~Exploration() { close(); }

void Exploration::close() {
  State& s = *state_;
  std::lock_guard<std::mutex> lock(s.m);
  s.gone = true;
  s.closed = true;
  s.cancel = true;
  s.jobs.clear();
  s.cv.notify_one();
}

void Exploration::on_message(const std::string& text) {
  State& s = *state_;
  std::string type = "message";
  int64_t id = 0;
  try {
    if (text.size() > s.options.max_message_bytes)
      throw InputError("message of " + std::to_string(text.size()) + " bytes is over the limit of " +
                       std::to_string(s.options.max_message_bytes));
    json m;
    try {
      m = json::parse(text);
    } catch (const json::parse_error& e) {
      throw InputError(std::string("message is not JSON: ") + e.what());
    }
    type = check_message(m);
    id = id_field(m);
    if (type == "list") {
      const std::string path = string_field(m, "path", ".");
      json entries = json::array();
      for (const DirEntry& e : s.root.list(path))
        entries.push_back({{"name", e.name}, {"dir", e.is_dir}, {"size", e.size}});
      s.send({{"type", "listing"}, {"path", s.root.relative(s.root.resolve(path))}, {"entries", entries}});
    } else if (type == "cancel") {
      s.cancel_all();
    } else {
      if ((type == "render" || type == "export" || type == "save_scene") && !m.contains("scene"))
        throw InputError("message '" + type + "' needs a \"scene\" object");
      s.enqueue(std::move(m));
    }
  } catch (const InputError& e) {
    s.send_error(type, id, e.what());
  } catch (const std::exception& e) {
    s.send_error(type, id, std::string("internal error: ") + e.what());
  }
}

}  // namespace gridlight::server
