// tourgen serve: the interactive page (src/serve/server.h) until Ctrl-C.
#include <csignal>
#include <cstdio>
#include <unistd.h>

#include "commands.h"
#include "model_args.h"
#include "tourgen/base/diagnostics.h"
#include "tourgen/serve/server.h"

namespace tourgen::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

struct ServeCliOptions {
  std::string tour = "tours/factory-demo.yaml";
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string out = "output/serve";
  std::string size = "640x360";
  bool print_port = false;
};

std::string selfExe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "tourgen";
}

}  // namespace

Run addServeCommand(CLI::App& app) {
  auto o = std::make_shared<ServeCliOptions>();
  CLI::App* cmd = app.add_subcommand("serve", "The interactive page: click stops on the map, plan, play, drag the camera");
  cmd->add_option("TOUR", o->tour, "Tour file to start from (default tours/factory-demo.yaml)");
  cmd->add_option("--port", o->port, "Port (default 8080; 0 picks a free one)")->check(CLI::Range(0, 65535));
  cmd->add_option("--host", o->host, "Address to listen on (default 127.0.0.1: this machine only)");
  cmd->add_option("--out", o->out, "Folder for saved tours and rendered videos (default output/serve)");
  cmd->add_option("--size", o->size, "Preview frame size WxH (default 640x360)");
  cmd->add_flag("--print-port", o->print_port, "Print only the port on stdout once listening (for scripts and tests)");
  cmd->footer(
      "Open the printed address in a browser. Stop with Ctrl-C.\n\n"
      "Examples:\n"
      "  tourgen serve\n"
      "  tourgen serve tours/factory-demo.yaml --port 8081\n");
  return [o] {
    serve::ServeOptions so;
    so.tour_path = o->tour, so.host = o->host, so.port = o->port, so.out_dir = o->out;
    int w = 0, h = 0;
    if (!cli::parseWholePair(o->size, 'x', w, h) || w < 16 || h < 16 || w > 1920 || h > 1080) {
      std::fprintf(stderr, "tourgen: error: --size %s: give WxH, 16x16 .. 1920x1080 (e.g. 640x360)\n", o->size.c_str());
      return static_cast<int>(kExitBadInput);
    }
    so.preview_w = w, so.preview_h = h;
    so.tourgen_exe = selfExe();
    Diagnostics diag;
    std::unique_ptr<serve::TourServer> server = serve::TourServer::start(so, diag);
    for (const Diagnostic& d : diag.items()) std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
    if (!server) return static_cast<int>(kExitBadInput);
    if (o->host != "127.0.0.1" && o->host != "localhost" && o->host != "::1")
      std::fprintf(stderr, "tourgen: warning: --host %s: the page is open to other machines on that network; anyone "
                           "reaching it can plan, save and render here\n", o->host.c_str());
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGPIPE, SIG_IGN);
    if (o->print_port) std::printf("%d\n", server->port());
    else std::printf("tourgen serve: %s (tour %s; Ctrl-C stops)\n", server->url().c_str(), o->tour.c_str());
    std::fflush(stdout);
    while (!g_stop) pause();
    std::fprintf(stderr, "tourgen serve: stopping\n");
    server->stop();
    return 0;
  };
}

}  // namespace tourgen::cli
