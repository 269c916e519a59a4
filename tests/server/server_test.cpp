// gridlight serve over a real socket: the server runs in this process on an
// ephemeral loopback port, and Beast clients speak HTTP and the WebSocket
// protocol (docs/serve.md) to it.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "gridlight/error.h"
#include "gridlight/image.h"
#include "host/cli_helpers.h"
#include "server/server.h"
#include "test_util.h"

namespace gridlight::test {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
namespace fs = std::filesystem;
using tcp = net::ip::tcp;
using json = nlohmann::json;

struct Message {
  bool binary = false;
  json header;          // text: the message; binary: its header
  std::string payload;  // binary only
};

// A WebSocket client with deadlines on every read.
class Client {
 public:
  explicit Client(int port, const std::string& target = "/ws") : ws_(net::make_strand(ioc_)) {
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), (unsigned short)port));
    ws_.handshake("127.0.0.1:" + std::to_string(port), target);
  }

  void send(const json& m) { send_text(m.dump()); }
  void send_text(const std::string& text) {
    ws_.text(true);
    ws_.write(net::buffer(text));
  }
  void send_binary(const std::string& bytes) {
    ws_.binary(true);
    ws_.write(net::buffer(bytes));
  }

  // The next message, or nullopt after `seconds` or when the connection ends.
  std::optional<Message> next(double seconds = 60) {
    beast::flat_buffer buf;
    bool done = false;
    beast::error_code ec;
    ws_.async_read(buf, [&](beast::error_code e, size_t) {
      ec = e;
      done = true;
    });
    ioc_.restart();
    ioc_.run_for(std::chrono::milliseconds(int64_t(seconds * 1000)));
    if (!done) {
      beast::get_lowest_layer(ws_).cancel();
      ioc_.restart();
      ioc_.run_for(std::chrono::seconds(5));
      closed_ = true;
      return std::nullopt;
    }
    if (ec) {
      closed_ = true;
      close_reason_ = ws_.reason().reason.c_str();
      close_code_ = ws_.reason().code;
      return std::nullopt;
    }
    Message m;
    const std::string data = beast::buffers_to_string(buf.data());
    m.binary = ws_.got_binary();
    if (!m.binary) {
      m.header = json::parse(data);
      return m;
    }
    uint32_t n = 0;
    for (int b = 0; b < 4; ++b) n |= uint32_t(static_cast<unsigned char>(data[size_t(b)])) << (8 * b);
    m.header = json::parse(data.substr(4, n));
    m.payload = data.substr(4 + n);
    return m;
  }

  // Skips progress messages (and anything else `skip` names) until a
  // message of `type` (a frame or file header's type counts too).
  Message until(const std::string& type, double seconds = 60) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(int64_t(seconds * 1000));
    for (;;) {
      const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) break;
      std::optional<Message> m = next(left);
      if (!m) break;
      if (m->header.value("type", "") == type) return *m;
      if (m->header.value("type", "") == "error" && type != "error")
        ADD_FAILURE() << "waiting for '" << type << "', got error: " << m->header.dump();
      seen_.push_back(*m);
    }
    ADD_FAILURE() << "no '" << type << "' message";
    return Message{};
  }

  bool closed() const { return closed_; }
  int close_code() const { return close_code_; }
  const std::vector<Message>& seen() const { return seen_; }

 private:
  net::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  bool closed_ = false;
  std::string close_reason_;
  int close_code_ = 0;
  std::vector<Message> seen_;
};

struct HttpReply {
  int status = 0;
  std::string body, content_type;
};

HttpReply http_get(int port, const std::string& target, http::verb verb = http::verb::get,
                   const std::string& cookie = "") {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), (unsigned short)port));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, "127.0.0.1");
  if (!cookie.empty()) req.set(http::field::cookie, cookie);
  http::write(stream, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(stream, buf, res);
  HttpReply r;
  r.status = int(res.result_int());
  r.body = res.body();
  r.content_type = std::string(res[http::field::content_type]);
  return r;
}

// A running server over a fresh data root.
struct Served {
  std::string root;
  std::unique_ptr<server::Server> srv;
  explicit Served(const std::string& bind = "127.0.0.1", const std::string& token = "",
                  const Scene* initial = nullptr) {
    root = temp_dir();
    server::ServeOptions o;
    o.bind = bind;
    o.port = 0;
    o.token = token;
    o.data_root = root;
    srv = std::make_unique<server::Server>(o, initial);
    srv->start();
  }
  int port() const { return srv->port(); }
};

// The scene of a "loaded" message, loaded into a new tab.
json load_demo(Client& c) {
  c.until("hello");
  c.send({{"type", "demo"}});
  return c.until("loaded").header["scene"];
}

// PNG bytes of `gridlight render` of a scene written to a file.
std::string cli_png(const json& scene, const std::string& dir, const std::string& name) {
  const std::string scene_path = dir + "/" + name + ".json";
  std::ofstream(scene_path) << scene.dump(2);
  const std::string png = dir + "/" + name + ".png";
  const CliResult r = run_gridlight({"render", scene_path, "-o", png, "-q"});
  EXPECT_EQ(r.code, 0) << r.describe();
  return read_file(png);
}

TEST(Serve, ServesOnlyTheEmbeddedPage) {
  Served s;
  HttpReply r = http_get(s.port(), "/");
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.body.find("gridlight"), std::string::npos);
  EXPECT_NE(r.content_type.find("text/html"), std::string::npos);
  EXPECT_EQ(http_get(s.port(), "/app.js").status, 200);
  EXPECT_EQ(http_get(s.port(), "/style.css").status, 200);
  std::ofstream(s.root + "/data.txt") << "not served";
  for (const char* t : {"/data.txt", "/nothing", "/../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/..%2fetc%2fpasswd",
                        "//etc/passwd", "/app.js/../../etc/passwd"}) {
    const HttpReply bad = http_get(s.port(), t);
    EXPECT_EQ(bad.status, 404) << t;
    EXPECT_EQ(bad.body.find("root:"), std::string::npos) << t;
  }
  EXPECT_EQ(http_get(s.port(), "/", http::verb::post).status, 405);
}

TEST(Serve, DemoFramesEqualTheCliRenderAndATransferFunctionEditRecomposites) {
  Served s;
  Client c(s.port());
  json scene = load_demo(c);
  scene["image"]["width"] = 160;
  scene["image"]["height"] = 120;
  const std::string dir = temp_dir();

  c.send({{"type", "render"}, {"id", 1}, {"scene", scene}});
  Message f = c.until("frame");
  EXPECT_EQ(f.header["id"], 1);
  EXPECT_EQ(f.header["mode"], "render");
  EXPECT_EQ(f.header["width"], 160);
  EXPECT_EQ(f.header["height"], 120);
  EXPECT_EQ(f.payload, cli_png(scene, dir, "first")) << "the frame's PNG differs from gridlight render's";
  {
    const std::string p = dir + "/frame.png";
    std::ofstream(p, std::ios::binary) << f.payload;
    int w = 0, h = 0;
    EXPECT_EQ(read_png_rgb(p, &w, &h).size(), size_t(160 * 120 * 3));
    EXPECT_EQ(w, 160);
    EXPECT_EQ(h, 120);
  }

  // Transfer-function edits at the same view: the first keeps the lists (if
  // the idle pass has not), the next ones re-composite them.
  std::vector<std::string> modes;
  for (int k = 0; k < 3; ++k) {
    scene["transfer_function"]["opacity"][1][1] = 0.05 + 0.1 * k;
    c.send({{"type", "render"}, {"id", 2 + k}, {"scene", scene}});
    f = c.until("frame");
    EXPECT_EQ(f.header["id"], 2 + k);
    modes.push_back(f.header["mode"]);
    EXPECT_EQ(f.payload, cli_png(scene, dir, "tf" + std::to_string(k))) << "edit " << k << ", mode " << modes.back();
  }
  EXPECT_EQ(modes.back(), "recomposite");

  // A preview is a quarter of the pixels; the full frame after it is exact.
  scene["camera"]["position"][0] = scene["camera"]["position"][0].get<double>() + 1.5;
  c.send({{"type", "render"}, {"id", 10}, {"scene", scene}, {"preview", true}});
  f = c.until("frame");
  EXPECT_EQ(f.header["mode"], "preview");
  EXPECT_EQ(f.header["width"], 80);
  EXPECT_EQ(f.header["height"], 60);
  c.send({{"type", "render"}, {"id", 11}, {"scene", scene}});
  f = c.until("frame");
  EXPECT_EQ(f.header["mode"], "render");
  EXPECT_EQ(f.payload, cli_png(scene, dir, "moved"));

  // Export: the EXR the CLI writes, and the PNG.
  c.send({{"type", "export"}, {"id", 12}, {"scene", scene}, {"format", "exr"}});
  Message file = c.until("file");
  EXPECT_EQ(file.header["name"], "gridlight.exr");
  const std::string exr = dir + "/export.exr";
  std::ofstream(exr, std::ios::binary) << file.payload;
  EXPECT_EQ(read_exr(exr).width, 160);
}

TEST(Serve, PathsOutsideTheDataRootAreRefused) {
  Served s;
  const std::string outside = temp_dir();
  std::ofstream(outside + "/secret.xyz") << "TOP-SECRET-CONTENT";
  std::ofstream(outside + "/preset.json") << R"([{"Name":"x","RGBPoints":[0,0,0,0,1,1,1,1]}])";
  fs::create_directory(s.root + "/sub");
  std::ofstream(s.root + "/sub/inside.txt") << "ok";
  fs::create_directory_symlink(outside, s.root + "/escape");
  fs::create_symlink(outside + "/secret.xyz", s.root + "/escape_file.xyz");
  fs::create_symlink(s.root + "/sub/inside.txt", s.root + "/inner_link.txt");

  Client c(s.port());
  c.until("hello");
  c.send({{"type", "list"}, {"path", "."}});
  Message l = c.until("listing");
  std::set<std::string> names;
  for (const json& e : l.header["entries"]) names.insert(e["name"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"sub", "inner_link.txt"})) << l.header.dump();

  auto refused = [&](const json& m, const std::string& what) {
    c.send(m);
    Message e = c.until("error", 60);
    EXPECT_FALSE(e.header.value("message", "").empty()) << what;
    return e.header.value("message", "");
  };
  for (const std::string p : {"..", "../", "/", "/etc", "escape", "sub/../..", "%2e%2e", "sub/%2e%2e/%2e%2e"})
    refused({{"type", "list"}, {"path", p}}, "list " + p);
  const std::string rel_outside = fs::relative(outside + "/secret.xyz", s.root).string();
  for (const std::string& p : {rel_outside, outside + "/secret.xyz", std::string("escape/secret.xyz"),
                              std::string("escape_file.xyz"), std::string("%2e%2e/secret.xyz")}) {
    const std::string msg = refused({{"type", "open"}, {"grid", p}}, "open " + p);
    EXPECT_EQ(msg.find("TOP-SECRET"), std::string::npos) << msg;  // names the path, never its content
  }
  // Scenes naming files outside: data, geometry, a ParaView preset; each
  // refused before anything is read.
  const std::string bad_data = json({{"data", {{"grid", rel_outside}}}}).dump();
  EXPECT_NE(refused({{"type", "load_scene"}, {"text", bad_data}}, "scene data").find("outside the data root"),
            std::string::npos);
  const std::string bad_tf =
      json({{"data", {{"grid", "builtin:demo"}}},
            {"transfer_function", {{"color", {{"paraview", outside + "/preset.json"}}}}}})
          .dump();
  EXPECT_NE(refused({{"type", "load_scene"}, {"text", bad_tf}}, "scene preset").find("outside the data root"),
            std::string::npos);
  const std::string bad_geo =
      json({{"data", {{"grid", "builtin:demo"}}}, {"geometry", {{{"file", "escape/x.obj"}}}}}).dump();
  EXPECT_NE(refused({{"type", "load_scene"}, {"text", bad_geo}}, "scene geometry").find("outside the data root"),
            std::string::npos);
  refused({{"type", "load_scene"}, {"path", "escape/x.json"}}, "scene file through a symlink");

  // Nothing is written outside: save_scene to .., through a symlinked
  // folder, or over a symlink.
  c.send({{"type", "demo"}});
  json scene = c.until("loaded").header["scene"];
  refused({{"type", "save_scene"}, {"path", "../saved.json"}, {"scene", scene}}, "save ..");
  refused({{"type", "save_scene"}, {"path", "escape/saved.json"}, {"scene", scene}}, "save via symlink");
  refused({{"type", "save_scene"}, {"path", "inner_link.txt"}, {"scene", scene}}, "not .json");
  EXPECT_EQ(dir_entries(outside), (std::set<std::string>{"secret.xyz", "preset.json"}));
  EXPECT_FALSE(fs::exists(fs::path(s.root).parent_path() / "saved.json"));
  c.send({{"type", "save_scene"}, {"path", "sub/view.json"}, {"scene", scene}});
  EXPECT_EQ(c.until("saved").header["path"], "sub/view.json");
  EXPECT_TRUE(fs::exists(s.root + "/sub/view.json"));
}

TEST(Serve, MalformedMessagesGetErrorsWhileAnotherClientKeepsWorking) {
  Served s;
  Client bad(s.port()), good(s.port());
  json scene = load_demo(good);
  scene["image"]["width"] = 64;
  scene["image"]["height"] = 48;
  bad.until("hello");
  auto error_for = [&](auto&& send) {
    send();
    return bad.until("error", 30).header.value("message", "");
  };
  EXPECT_NE(error_for([&] { bad.send_text("not json {"); }).find("not JSON"), std::string::npos);
  EXPECT_NE(error_for([&] { bad.send_text("[1,2]"); }).find("JSON object"), std::string::npos);
  EXPECT_NE(error_for([&] { bad.send({{"type", "bogus"}}); }).find("unknown message type"), std::string::npos);
  EXPECT_NE(error_for([&] { bad.send({{"type", "list"}, {"colour", 1}}); }).find("unknown field 'colour'"),
            std::string::npos);
  EXPECT_NE(error_for([&] { bad.send({{"type", "render"}, {"id", 1}}); }).find("needs a \"scene\""), std::string::npos);
  EXPECT_NE(error_for([&] { bad.send({{"type", "render"}, {"id", "x"}, {"scene", scene}}); }).find("'id'"),
            std::string::npos);
  EXPECT_NE(error_for([&] { bad.send_binary("\x01\x02"); }).find("binary"), std::string::npos);
  EXPECT_NE(error_for([&] { bad.send_text(std::string(2 << 20, ' ')); }).find("over the limit"), std::string::npos);
  // Scene values the parser refuses, named by key.
  json wrong = scene;
  wrong["image"]["width"] = -4;
  EXPECT_NE(error_for([&] { bad.send({{"type", "render"}, {"id", 2}, {"scene", wrong}}); }).find("image.width"),
            std::string::npos);
  wrong = scene;
  wrong["camera"]["zoom"] = 2;
  EXPECT_NE(error_for([&] { bad.send({{"type", "render"}, {"id", 3}, {"scene", wrong}}); }).find("camera.zoom"),
            std::string::npos);
  wrong = scene;
  wrong["image"]["width"] = 8000;
  wrong["image"]["height"] = 8000;
  EXPECT_NE(error_for([&] { bad.send({{"type", "render"}, {"id", 4}, {"scene", wrong}}); }).find("limit"),
            std::string::npos);
  EXPECT_NE(error_for([&] { bad.send({{"type", "open"}, {"grid", "missing.xyz"}}); }).find("missing.xyz"),
            std::string::npos);
  // The bad client is still served, and the good one never noticed.
  bad.send({{"type", "list"}});
  EXPECT_EQ(bad.until("listing").header["path"], ".");
  good.send({{"type", "render"}, {"id", 7}, {"scene", scene}});
  EXPECT_EQ(good.until("frame").header["id"], 7);
  EXPECT_TRUE(good.seen().empty() || good.seen().front().header["type"] != "error");

  // Over the WebSocket limit: that connection is closed (1009), the other stays.
  Client huge(s.port());
  huge.until("hello");
  huge.send_text(std::string(9 << 20, ' '));
  EXPECT_FALSE(huge.next(30).has_value());
  EXPECT_TRUE(huge.closed());
  good.send({{"type", "render"}, {"id", 8}, {"scene", scene}});
  EXPECT_EQ(good.until("frame").header["id"], 8);
}

TEST(Serve, NewerRequestsSupersedeQueuedOnesAndFramesNeverGoBackwards) {
  Served s;
  Client c(s.port());
  json scene = load_demo(c);
  scene["image"]["width"] = 256;
  scene["image"]["height"] = 192;
  for (int id = 1; id <= 6; ++id) {
    scene["transfer_function"]["opacity"][1][1] = 0.02 * id;
    c.send({{"type", "render"}, {"id", id}, {"scene", scene}});
  }
  int64_t last = 0;
  std::vector<int64_t> superseded;
  for (;;) {
    std::optional<Message> m = c.next(120);
    ASSERT_TRUE(m.has_value());
    const std::string type = m->header.value("type", "");
    if (type == "superseded") superseded.push_back(m->header["id"]);
    if (type != "frame") continue;
    const int64_t id = m->header["id"];
    EXPECT_GT(id, last) << "a frame older than one already sent";
    last = id;
    if (id == 6) break;
  }
  EXPECT_FALSE(superseded.empty()) << "six requests at once, and none was superseded";
}

TEST(Serve, CancelStopsALongRenderAndADisconnectMidFrameHurtsNoOne) {
  Served s;
  Client c(s.port());
  json scene = load_demo(c);
  scene["image"]["width"] = 1600;
  scene["image"]["height"] = 1200;
  scene["image"]["samples_per_pixel"] = 16;
  c.send({{"type", "render"}, {"id", 1}, {"scene", scene}});
  c.until("progress", 120);
  c.send({{"type", "cancel"}});
  Message m = c.until("cancelled", 120);
  EXPECT_EQ(m.header["id"], 1);

  {
    Client gone(s.port());
    json sc = load_demo(gone);
    sc["image"] = scene["image"];
    gone.send({{"type", "render"}, {"id", 1}, {"scene", sc}});
    gone.until("progress", 120);
  }  // closed mid-frame
  scene["image"]["width"] = 64;
  scene["image"]["height"] = 48;
  scene["image"]["samples_per_pixel"] = 1;
  c.send({{"type", "render"}, {"id", 2}, {"scene", scene}});
  EXPECT_EQ(c.until("frame").header["id"], 2);
  const auto t0 = std::chrono::steady_clock::now();
  s.srv->stop();  // waits for every worker: no hang
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30));
}

TEST(Serve, BeyondLoopbackEveryRequestNeedsTheToken) {
  {
    server::ServeOptions o;
    o.bind = "0.0.0.0";
    o.port = 0;
    o.data_root = temp_dir();
    EXPECT_THROW(server::Server(o, nullptr), InputError);
  }
  Served s("0.0.0.0", "c0ffee42");
  EXPECT_NE(s.srv->url().find("?token=c0ffee42"), std::string::npos);
  EXPECT_EQ(http_get(s.port(), "/").status, 401);
  EXPECT_EQ(http_get(s.port(), "/app.js").status, 401);
  EXPECT_EQ(http_get(s.port(), "/?token=wrong").status, 401);
  EXPECT_EQ(http_get(s.port(), "/?token=c0ffee4").status, 401);
  EXPECT_EQ(http_get(s.port(), "/?token=c0ffee42").status, 200);
  EXPECT_EQ(http_get(s.port(), "/app.js", http::verb::get, "gridlight_token=c0ffee42").status, 200);
  EXPECT_THROW(Client(s.port(), "/ws"), boost::system::system_error);
  EXPECT_THROW(Client(s.port(), "/ws?token=nope"), boost::system::system_error);
  Client ok(s.port(), "/ws?token=c0ffee42");
  EXPECT_EQ(ok.until("hello").header["type"], "hello");
}

TEST(Serve, AnInitialSceneLoadsIntoEveryTabAndMustLieInsideTheRoot) {
  Scene demo = builtin_demo_scene();
  Served s("127.0.0.1", "", &demo);
  Client a(s.port()), b(s.port());
  EXPECT_EQ(a.until("loaded").header["info"]["scalar"], "velocity_magnitude");
  EXPECT_EQ(b.until("loaded").header["info"]["blocks"], 2);
  const std::string outside = temp_dir();
  const CliResult w = run_gridlight({"demo", "--write", outside});
  ASSERT_EQ(w.code, 0) << w.describe();
  Scene far = load_scene(outside + "/demo.json");
  server::ServeOptions o;
  o.port = 0;
  o.data_root = temp_dir();
  EXPECT_THROW(server::Server(o, &far), InputError);
}

}  // namespace
}  // namespace gridlight::test
