#pragma once
// tourgen serve: the paper's interactive system as a local web page (issue 20). An HTTP and
// WebSocket server (civetweb: small, maintained, packaged by Debian, HTTP and WebSocket in one
// C API with its own thread pool) that serves one page and its assets, compiled in, and the
// files its sessions wrote — named exactly in a FileRegistry, so no path from a request
// reaches the file system — and runs one Session per WebSocket (/ws).
//
// Safety: binds 127.0.0.1 unless told otherwise; a WebSocket whose Origin is not this server's
// page is refused (another web site open in the same browser cannot drive it); at most
// max_sessions pages at once; messages over kMaxMessageBytes close their connection; every
// message is checked (protocol.h) before a session sees it.
#include <memory>
#include <string>

#include "tourgen/base/diagnostics.h"

namespace tourgen::serve {

struct ServeOptions {
  std::string tour_path;             ///< the tour the pages start from
  std::string host = "127.0.0.1";
  int port = 8080;                   ///< 0: any free port (port() says which)
  std::string out_dir = "output/serve";  ///< saved tours and renders (a folder tourgen owns)
  std::string tourgen_exe;           ///< this program (render jobs run `tourgen run`)
  int preview_w = 640, preview_h = 360;
  int max_sessions = 4;
};

class TourServer {
 public:
  /// Reads the tour, opens the output folder (openOutputInPlace) and starts listening.
  /// nullptr with one error in `diag` (exit 2: a bad tour or folder; a port in use).
  static std::unique_ptr<TourServer> start(const ServeOptions& options, Diagnostics& diag);
  ~TourServer();  ///< stop()
  TourServer(const TourServer&) = delete;
  TourServer& operator=(const TourServer&) = delete;
  int port() const;
  std::string url() const;
  int sessions() const;  ///< pages connected now
  /// Closes every connection, stops every session and the listener (idempotent).
  void stop();

 private:
  TourServer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The page's assets compiled into the program (page_assets.cpp, generated from src/serve/page/):
/// nullptr for a name that is not one of them.
struct PageAsset {
  const char* name;  ///< "index.html", "app.js", "app.css"
  const char* content_type;
  const unsigned char* data;
  std::size_t size;
};
const PageAsset* findPageAsset(const std::string& name);

}  // namespace tourgen::serve
