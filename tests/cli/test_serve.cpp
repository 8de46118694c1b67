// tourgen serve's bad input on the command line: one message naming the file or option,
// exit 2, and no server left running (each of these returns at once).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli/run_tourgen.h"
#include "test_paths.h"

namespace tourgen {
namespace {

using test::runTourgen;
using test::ScratchDir;
using test::sourcePath;

TEST(CliServe, ATourThatCannotBeReadIsExit2NamingIt) {
  ScratchDir d("cli_serve_tour");
  const test::RunResult r = runTourgen({"serve", (d.dir / "missing.yaml").string(), "--port", "0", "--out", (d.dir / "out").string()});
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
  const std::string bad = d.write("bad.yaml", "model: x.wrl\nguide: {stops: 7}\n");
  const test::RunResult b = runTourgen({"serve", bad, "--port", "0", "--out", (d.dir / "out").string()});
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("bad.yaml:"), std::string::npos) << b.err;
}

TEST(CliServe, BadOptionsAreExit2NamingThem) {
  ScratchDir d("cli_serve_opts");
  const std::string tour = sourcePath("tours/factory-demo.yaml"), out = (d.dir / "out").string();
  const test::RunResult size = runTourgen({"serve", tour, "--port", "0", "--out", out, "--size", "10x10"});
  EXPECT_EQ(size.status, 2);
  EXPECT_NE(size.err.find("--size"), std::string::npos) << size.err;
  // 4294967936 wrapped to 640 in sscanf("%d"): the server started at 640 x 360 (and ran on:
  // hence the timeout, which is far beyond a refusal's time).
  const test::RunResult wrapped = runTourgen({"serve", tour, "--port", "0", "--out", out, "--size", "4294967936x360"}, "timeout 20 ");
  EXPECT_EQ(wrapped.status, 2) << wrapped.err;
  EXPECT_NE(wrapped.err.find("--size"), std::string::npos) << wrapped.err;
  const test::RunResult port = runTourgen({"serve", tour, "--port", "70000", "--out", out});
  EXPECT_EQ(port.status, 2);
  EXPECT_NE(port.err.find("--port"), std::string::npos) << port.err;
}

TEST(CliServe, AFolderTourgenDidNotWriteIsRefused) {
  ScratchDir d("cli_serve_out");
  std::filesystem::create_directories(d.dir / "mine");
  std::ofstream(d.dir / "mine" / "notes.txt") << "keep\n";
  const test::RunResult r =
      runTourgen({"serve", sourcePath("tours/factory-demo.yaml"), "--port", "0", "--out", (d.dir / "mine").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("notes.txt"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(d.dir / "mine" / "notes.txt"));
}

TEST(CliServe, APortInUseIsExit2SayingSo) {
  ScratchDir d("cli_serve_port");
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(listen(fd, 1), 0);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const std::string port = std::to_string(ntohs(a.sin_port));
  const test::RunResult r =
      runTourgen({"serve", sourcePath("tours/factory-demo.yaml"), "--port", port, "--out", (d.dir / "out").string()});
  close(fd);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cannot listen"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(port), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d.dir / "out"));  // nothing left behind
}

}  // namespace
}  // namespace tourgen
