// gridlight serve [SCENE]: the browser client's server (docs/serve.md).
#include <csignal>
#include <filesystem>
#include <iostream>
#include <pthread.h>

#include "cli.h"
#include "gridlight/error.h"
#include "server/server.h"

namespace gridlight::cli {
namespace {

const char* kHelp =
    "usage: gridlight serve [SCENE] [--port N] [--data-root DIR] [--bind ADDR] [--token T]\n"
    "\n"
    "Serves the interactive page: open the URL it prints in a browser. SCENE (a scene file, or\n"
    "'demo') is loaded into every new tab; the page opens files under the data root only.\n"
    "  --port N          TCP port (default 8080; 0 picks a free one)\n"
    "  --data-root DIR   the folder the page may read and save in (default: SCENE's folder,\n"
    "                    else the current folder); nothing outside it is read or listed\n"
    "  --bind ADDR       address to listen on (default 127.0.0.1); any other than loopback\n"
    "                    needs a token\n"
    "  --token T         every request must carry T (the printed URL does); generated and\n"
    "                    printed when --bind is not loopback and no token is given\n"
    "  --device N        OpenCL device number (see 'gridlight devices')\n"
    "  -q, --quiet       print only the URL\n"
    "From a workstation: ssh -L 8080:127.0.0.1:8080 HOST, then open http://localhost:8080/.\n"
    "Ctrl-C (or SIGTERM) stops the server. Manual: docs/serve.md.\n";

}  // namespace

int serve_command(const Args& args) {
  if (has_help(args)) {
    std::cout << kHelp;
    return 0;
  }
  std::string scene_arg;
  server::ServeOptions o;
  bool root_given = false, quiet = false;
  int device = -1;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--port") o.port = int(parse_count("--port", need_value(args, i), 0, 65535));
    else if (a == "--data-root") o.data_root = need_value(args, i), root_given = true;
    else if (a == "--bind") o.bind = need_value(args, i);
    else if (a == "--token") o.token = need_value(args, i);
    else if (a == "--device") device = parse_device(need_value(args, i));
    else if (a == "-q" || a == "--quiet") quiet = true;
    else if (!a.empty() && a[0] == '-') throw UsageError("serve: unknown option '" + a + "' (try gridlight serve --help)");
    else if (scene_arg.empty()) scene_arg = a;
    else throw UsageError("serve takes one scene (got '" + scene_arg + "' and '" + a + "')");
  }
  if (o.token.empty() && !server::is_loopback(o.bind)) {
    o.token = server::random_token();
    std::cerr << "gridlight serve: --bind " << o.bind << " is beyond loopback: generated a token\n";
  }
  if (o.token.find_first_of(" ;&=?#\"\r\n") != std::string::npos)
    throw UsageError("--token: use letters and digits only");
  const Environment env = read_environment();
  o.device = device_options(device);
  o.exploration.render = env.render;
  std::unique_ptr<Scene> scene;
  if (scene_arg == "demo") {
    scene = std::make_unique<Scene>(builtin_demo_scene());
  } else if (!scene_arg.empty()) {
    scene = std::make_unique<Scene>(load_scene(scene_arg));
    if (!root_given) o.data_root = std::filesystem::absolute(scene_arg).parent_path().string();
  }
  if (!quiet) o.log = [](const std::string& line) { std::cerr << "gridlight serve: " << line << "\n"; };

  // SIGINT and SIGTERM go to a thread that stops the server; every other
  // thread (the server's) starts with them blocked.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  server::Server srv(o, scene.get());
  srv.start();
  std::cout << "gridlight serve: open " << srv.url() << std::endl;
  if (!quiet)
    std::cerr << "gridlight serve: device " << list_devices().at(size_t(o.device.index)).name << "; data root "
              << std::filesystem::canonical(o.data_root).string() << "; Ctrl-C stops\n";
  int sig = 0;
  sigwait(&stop_signals, &sig);
  if (!quiet) std::cerr << "gridlight serve: stopping (" << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ")\n";
  srv.stop();
  return 0;
}

}  // namespace gridlight::cli
