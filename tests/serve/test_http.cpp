// tourgen serve's replies and wire formats (protocol.h: clipUtf8, errorReply; http.h): the
// refusals of messages with multi-byte and ill-formed text are well-formed UTF-8 and JSON,
// request heads and paths are parsed within their bounds, Host and Origin are checked
// against a fixed list, and the WebSocket handshake and frames follow RFC 6455.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tourgen/serve/http.h"
#include "tourgen/serve/protocol.h"

namespace tourgen::serve {
namespace {

using Json = nlohmann::json;

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int k = 0; k < n; ++k) out += s;
  return out;
}

TEST(ServeReplies, Utf8IsCheckedByTheRfc) {
  EXPECT_TRUE(validUtf8(""));
  EXPECT_TRUE(validUtf8("plain"));
  EXPECT_TRUE(validUtf8("\xc3\xa9\xe2\x82\xac\xf0\x9f\x8f\xad"));  // é € 🏭
  EXPECT_FALSE(validUtf8("\xff\xfe"));
  EXPECT_FALSE(validUtf8("\xc3"));              // cut
  EXPECT_FALSE(validUtf8("\xe2\x82"));          // cut
  EXPECT_FALSE(validUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(validUtf8("\xe0\x80\xaf"));      // overlong
  EXPECT_FALSE(validUtf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(validUtf8("\xf4\x90\x80\x80"));  // beyond U+10FFFF
  EXPECT_FALSE(validUtf8("\x80"));              // a stray continuation byte
}

TEST(ServeReplies, ClippingCutsOnCharacterBoundaries) {
  EXPECT_EQ(clipUtf8("short", 40), "short");
  EXPECT_EQ(clipUtf8(std::string(40, 'a'), 40), std::string(40, 'a'));  // fits exactly: whole
  EXPECT_EQ(clipUtf8(std::string(41, 'a'), 40), std::string(37, 'a') + "...");
  // Every cut length of multi-byte text: well-formed, within the bound, a prefix of the text.
  for (const std::string unit : {"\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x8f\xad", "a\xe2\x82\xac"}) {
    const std::string text = repeat(unit, 30);
    for (std::size_t max = 3; max < text.size() + 3; ++max) {
      const std::string c = clipUtf8(text, max);
      EXPECT_TRUE(validUtf8(c)) << max;
      EXPECT_LE(c.size(), max);
      if (c.size() < text.size()) {
        ASSERT_GE(c.size(), 3u);
        EXPECT_EQ(c.substr(c.size() - 3), "...");
        EXPECT_EQ(text.compare(0, c.size() - 3, c, 0, c.size() - 3), 0);
      }
    }
  }
  EXPECT_EQ(clipUtf8("\xff\xfe ok", 40), "?? ok");  // ill-formed bytes replaced, never quoted
}

/// The messages of the report that aborted the server: each is refused with a reply that is
/// valid JSON, well-formed UTF-8 and names what was wrong.
TEST(ServeReplies, RefusalsOfMultiByteAndIllFormedTextAreWellFormed) {
  const std::string e30 = repeat("\xc3\xa9", 30), euro20 = repeat("\xe2\x82\xac", 20);
  const std::string bad[] = {
      "{\"type\":\"save\",\"name\":\"\xff\xfe\"}",
      "\xff\xfe\xfd",
      "{\"type\":\"" + e30 + "\"}",
      "{\"type\":\"hello\",\"" + e30 + "\":1}",
      "{\"type\":\"seek\",\"t\":\"a" + euro20 + "\"}",
      "{\"type\":\"edit\",\"stops\":[{\"x\":1,\"z\":2,\"label\":\"" + repeat("\xf0\x9f\x8f\xad", 40) + "\"}]}",
      "{\"type\":\"edit\",\"planner\":\"" + e30 + "\"}",
      "{\"type\":\"save\",\"name\":\"" + e30 + "\"}",
      "{\"type\":\"hello\"" + std::string("\xc3") + "}",
  };
  for (const std::string& text : bad) {
    std::string why, field;
    EXPECT_FALSE(parseClientMessage(text, why, field)) << text;
    EXPECT_TRUE(validUtf8(why)) << why;
    EXPECT_TRUE(validUtf8(field)) << field;
    const std::string reply = errorReply(why, field);
    const Json j = Json::parse(reply, nullptr, false);
    ASSERT_TRUE(j.is_object()) << reply;
    EXPECT_EQ(j["type"], "error");
    EXPECT_FALSE(j["message"].get<std::string>().empty());
    EXPECT_LE(j["message"].get<std::string>().size(), 400u);
  }
  // Anything at all as a reply's text: never a throw, always JSON.
  EXPECT_TRUE(Json::parse(errorReply("\xff\xfe\xc3", "\xed\xa0\x80"), nullptr, false).is_object());
}

TEST(ServeHttp, ParsesARequestHeadAndRefusesMalformedOnes) {
  HttpRequest r;
  std::size_t n = 0;
  std::string why;
  const std::string good = "GET /app.js?v=1 HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nUser-Agent:  x y \r\n\r\nBODY";
  ASSERT_EQ(parseRequestHead(good, r, n, why), HeadResult::Complete) << why;
  EXPECT_EQ(n, good.size() - 4);
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.target, "/app.js?v=1");
  ASSERT_TRUE(r.header("host"));
  EXPECT_EQ(*r.header("HOST"), "127.0.0.1:8080");
  EXPECT_EQ(*r.header("user-agent"), "x y");
  EXPECT_EQ(r.header("Origin"), nullptr);
  EXPECT_EQ(parseRequestHead("GET / HTTP/1.1\nHost: a\n\n", r, n, why), HeadResult::Complete);  // LF alone
  // Not yet complete, at every cut of a good head.
  for (std::size_t cut = 0; cut < good.size() - 5; ++cut)
    EXPECT_EQ(parseRequestHead(good.substr(0, cut), r, n, why), HeadResult::Incomplete) << cut;
  for (const std::string& bad : {std::string("GET /\r\n\r\n"), std::string("GET / HTTP/2\r\n\r\n"), std::string("GET  / HTTP/1.1\r\n\r\n"),
                                std::string("G\x01T / HTTP/1.1\r\n\r\n"), std::string("GET / HTTP/1.1\r\n: x\r\n\r\n"),
                                std::string("GET / HTTP/1.1\r\nHost: a\r\n folded\r\n\r\n"), std::string("GET / HTTP/1.1\r\nA\0B: c\r\n\r\n", 26),
                                std::string("GET / HTTP/1.1\r\nNoColon\r\n\r\n"), std::string("\r\n\r\n")})
    EXPECT_EQ(parseRequestHead(bad, r, n, why), HeadResult::Bad) << bad;
  // Too long: refused as soon as the bound is passed without an end.
  EXPECT_EQ(parseRequestHead("GET / HTTP/1.1\r\nX: " + std::string(kMaxHeadBytes, 'a'), r, n, why), HeadResult::Bad);
  std::string many = "GET / HTTP/1.1\r\n";
  for (std::size_t k = 0; k <= kMaxHeaders; ++k) many += "X" + std::to_string(k) + ": 1\r\n";
  EXPECT_EQ(parseRequestHead(many + "\r\n", r, n, why), HeadResult::Bad);
}

TEST(ServeHttp, PathsAreDecodedAndNeverCutShort) {
  EXPECT_EQ(decodeTargetPath("/"), "/");
  EXPECT_EQ(decodeTargetPath("/files/a%20b.yaml?x=%00#y"), "/files/a b.yaml");
  EXPECT_EQ(decodeTargetPath("/%2e%2e/etc"), "/../etc");  // decoded; the server then finds no such name
  for (const char* bad : {"", "app.js", "*", "http://evil/", "/app.js%00.png", "/a%0d%0aSet-Cookie", "/%7f", "/%", "/%2", "/%zz", "/a\x01"})
    EXPECT_FALSE(decodeTargetPath(bad)) << bad;
}

TEST(ServeHttp, OnlyRequestsAddressedToThisServerAreAnswered) {
  const std::vector<std::string> a = allowedHosts("127.0.0.1", 8080);
  for (const char* ok : {"127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080", "[::1]:8080"}) EXPECT_TRUE(hostAllowed(ok, a)) << ok;
  for (const char* bad : {"evil.example:8080", "127.0.0.1", "127.0.0.1:8081", "localhost", "127.0.0.1:8080.evil", "", "127.0.0.2:8080",
                          "localhost.:8080", "0.0.0.0:8080"})
    EXPECT_FALSE(hostAllowed(bad, a)) << bad;
  EXPECT_TRUE(originAllowed("http://127.0.0.1:8080", a));
  EXPECT_TRUE(originAllowed("http://localhost:8080", a));
  for (const char* bad : {"http://evil.example:8080", "https://127.0.0.1:8080", "null", "http://127.0.0.1:8080/", "127.0.0.1:8080", ""})
    EXPECT_FALSE(originAllowed(bad, a)) << bad;
  // The --host it listens on, and port 80 without its number.
  const std::vector<std::string> lan = allowedHosts("192.168.1.20", 80);
  EXPECT_TRUE(hostAllowed("192.168.1.20", lan));
  EXPECT_TRUE(hostAllowed("192.168.1.20:80", lan));
  EXPECT_TRUE(hostAllowed("localhost", lan));
  EXPECT_FALSE(hostAllowed("evil.example", lan));
  EXPECT_TRUE(hostAllowed("[fe80::1]:9000", allowedHosts("fe80::1", 9000)));
  EXPECT_FALSE(hostAllowed("0.0.0.0:9000", allowedHosts("0.0.0.0", 9000)));
}

TEST(ServeHttp, TheWebSocketHandshakeAndFramesFollowRfc6455) {
  // FIPS 180 test vectors, and the handshake example of RFC 6455 §1.3.
  const auto hex = [](const std::array<uint8_t, 20>& d) {
    std::string s;
    char b[3];
    for (uint8_t v : d) std::snprintf(b, sizeof b, "%02x", v), s += b;
    return s;
  };
  EXPECT_EQ(hex(sha1("abc")), "a9993e364706816aba3e25717850c26c9cd0d89d");
  EXPECT_EQ(hex(sha1("")), "da39a3ee5e6b4b0d3255bfef95601890afd80709");
  EXPECT_EQ(hex(sha1("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")), "84983e441c3bd26ebaae4aa1f95129e5e54670f1");
  EXPECT_EQ(hex(sha1(std::string(1000000, 'a'))), "34aa973cd4c4daa4f61eeb2bdbad27316534016f");
  EXPECT_EQ(websocketAccept("dGhlIHNhbXBsZSBub25jZQ=="), "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
  EXPECT_TRUE(validWebsocketKey("dGhlIHNhbXBsZSBub25jZQ=="));
  EXPECT_FALSE(validWebsocketKey("dGhlIHNhbXBsZSBub25jZQ="));
  EXPECT_FALSE(validWebsocketKey("dGhlIHNhbXBsZSBub25jZ\r=="));
  // Headers of each length form; a claimed length is read, not trusted.
  FrameHeader h;
  const uint8_t small[] = {0x81, 0x85, 1, 2, 3, 4};
  EXPECT_EQ(parseFrameHeader(small, 1, h), 0u);
  EXPECT_EQ(parseFrameHeader(small, 5, h), 0u);  // the mask not all there
  ASSERT_EQ(parseFrameHeader(small, 6, h), 6u);
  EXPECT_TRUE(h.fin);
  EXPECT_EQ(h.opcode, 1);
  EXPECT_TRUE(h.masked);
  EXPECT_EQ(h.payload_bytes, 5u);
  EXPECT_EQ(h.mask[3], 4);
  const uint8_t mid[] = {0x01, 0xFE, 0x12, 0x34, 9, 9, 9, 9};
  ASSERT_EQ(parseFrameHeader(mid, 8, h), 8u);
  EXPECT_FALSE(h.fin);
  EXPECT_EQ(h.payload_bytes, 0x1234u);
  const uint8_t huge[] = {0xC1, 0xFF, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 9, 9, 9, 9};
  ASSERT_EQ(parseFrameHeader(huge, 14, h), 14u);
  EXPECT_EQ(h.payload_bytes, uint64_t(1) << 40);
  EXPECT_TRUE(h.reserved_bits);
  EXPECT_EQ(frameOf(1, "hi"), std::string("\x81\x02hi"));
  EXPECT_EQ(frameOf(2, std::string(300, 'x')).substr(0, 4), std::string("\x82\x7e\x01\x2c"));
  EXPECT_EQ(frameOf(2, std::string(70000, 'x')).substr(0, 10), std::string("\x82\x7f\x00\x00\x00\x00\x00\x01\x11\x70", 10));
}

}  // namespace
}  // namespace tourgen::serve
