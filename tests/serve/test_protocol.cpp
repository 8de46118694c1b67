// tourgen serve's message checks (protocol.h): every refusal names its field.
#include <gtest/gtest.h>

#include <string>

#include "tourgen/serve/protocol.h"

namespace tourgen::serve {
namespace {

struct Refused {
  std::string why, field;
};

Refused refuse(const std::string& text) {
  Refused r;
  EXPECT_FALSE(parseClientMessage(text, r.why, r.field)) << text;
  EXPECT_FALSE(r.why.empty()) << text;
  return r;
}

ClientMessage accept(const std::string& text) {
  std::string why, field;
  const std::optional<ClientMessage> m = parseClientMessage(text, why, field);
  EXPECT_TRUE(m) << text << ": " << why;
  return m ? *m : ClientMessage{};
}

TEST(ServeProtocol, TakesEveryMessageTypeWithItsFields) {
  EXPECT_EQ(accept(R"({"type":"hello"})").type, MessageType::Hello);
  EXPECT_EQ(accept(R"({"type":"plan"})").type, MessageType::Plan);
  EXPECT_DOUBLE_EQ(accept(R"({"type":"play","speed":2})").speed, 2);
  EXPECT_DOUBLE_EQ(accept(R"({"type":"seek","t":12.5})").t_s, 12.5);
  EXPECT_DOUBLE_EQ(accept(R"({"type":"speed","value":0.5})").speed, 0.5);
  const ClientMessage d = accept(R"({"type":"drag","dx":0.25,"dy":-1})");
  EXPECT_DOUBLE_EQ(d.dx, 0.25);
  EXPECT_DOUBLE_EQ(d.dy, -1);
  EXPECT_FALSE(d.height);
  EXPECT_TRUE(accept(R"({"type":"drag","dx":0,"dy":-0.5,"height":true})").height);  // the page's Shift-drag
  EXPECT_FALSE(accept(R"({"type":"drag","dx":0,"dy":-0.5,"height":false})").height);
  EXPECT_EQ(accept(R"({"type":"drag_end"})").type, MessageType::DragEnd);
  EXPECT_EQ(accept(R"({"type":"save","name":"my-tour_2"})").name, "my-tour_2");
  EXPECT_EQ(accept(R"({"type":"render"})").type, MessageType::Render);
  const ClientMessage e = accept(
      R"({"type":"edit","stops":[{"x":1,"z":-2,"dwell":3,"label":"Press 2 \u00e9"},{"x":4,"z":5}],)"
      R"("start":{"x":0,"z":0,"heading":90},"preferences":[{"from":0,"to":10,"l0":2.5,"alpha0":-30,"w":[1,2,3,4]}],)"
      R"("planner":"optimal","online":"viability"})");
  ASSERT_TRUE(e.stops);
  ASSERT_EQ(e.stops->size(), 2u);
  EXPECT_EQ((*e.stops)[0].label, "Press 2 \xc3\xa9");
  EXPECT_DOUBLE_EQ((*e.stops)[0].dwell_s, 3);
  EXPECT_DOUBLE_EQ((*e.stops)[1].z_m, 5);
  EXPECT_EQ((*e.stops)[1].label, "");
  ASSERT_TRUE(e.start);
  EXPECT_TRUE(e.start->heading_given);
  ASSERT_TRUE(e.preferences);
  EXPECT_DOUBLE_EQ((*e.preferences)[0].w[3], 4);
  EXPECT_DOUBLE_EQ(*(*e.preferences)[0].alpha0_deg, -30);
  EXPECT_EQ(*e.planner, "optimal");
  EXPECT_EQ(*e.online, "viability");
  EXPECT_FALSE((*e.preferences)[0].h0_m);
  EXPECT_FALSE((*e.preferences)[0].w5);
  // Camera height levels: h0 and a fifth weight (the session checks them against the levels).
  const ClientMessage h = accept(R"({"type":"edit","preferences":[{"from":0,"to":10,"h0":3.3,"w":[1,2,3,4,5]}]})");
  ASSERT_TRUE(h.preferences);
  EXPECT_DOUBLE_EQ(*(*h.preferences)[0].h0_m, 3.3);
  EXPECT_DOUBLE_EQ(*(*h.preferences)[0].w5, 5);
  EXPECT_DOUBLE_EQ((*h.preferences)[0].w[3], 4);
  // Parts not given stay unset (the session keeps them).
  const ClientMessage only = accept(R"({"type":"edit","online":"off"})");
  EXPECT_FALSE(only.stops);
  EXPECT_FALSE(only.preferences);
}

TEST(ServeProtocol, RefusesWhatIsNotAMessage) {
  EXPECT_NE(refuse("not json").why.find("not JSON"), std::string::npos);
  refuse("");
  refuse("[1,2]");
  refuse("42");
  EXPECT_EQ(refuse(R"({"kind":"hello"})").field, "type");
  EXPECT_EQ(refuse(R"({"type":7})").field, "type");
  const Refused r = refuse(R"({"type":"explode"})");
  EXPECT_EQ(r.field, "type");
  EXPECT_NE(r.why.find("explode"), std::string::npos);
  // Invalid UTF-8 inside a string.
  refuse("{\"type\":\"save\",\"name\":\"\xff\xfe\"}");
  // A truncated message.
  refuse(R"({"type":"edit","stops":[{"x":1,)");
}

TEST(ServeProtocol, RefusesUnknownKeysAndWrongTypesNamingTheField) {
  EXPECT_EQ(refuse(R"({"type":"hello","extra":1})").field, "extra");
  EXPECT_EQ(refuse(R"({"type":"plan","stops":[]})").field, "stops");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":1,"z":2,"colour":"red"}]})").field, "stops[0].colour");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":"1","z":2}]})").field, "stops[0].x");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":1}]})").field, "stops[0].z");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":1,"z":2},{"x":1,"z":2,"dwell":"long"}]})").field, "stops[1].dwell");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":1,"z":2,"label":5}]})").field, "stops[0].label");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":{"x":1}})").field, "stops");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[7]})").field, "stops[0]");
  EXPECT_EQ(refuse(R"({"type":"edit","start":[0,0]})").field, "start");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"w":[1,2,3]}]})").field, "preferences[0].w");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"w":[1,2,3,"x"]}]})").field, "preferences[0].w[3]");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"w":[1,2,3,4,5,6]}]})").field, "preferences[0].w");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"w":[1,2,3,4,"x"]}]})").field, "preferences[0].w[4]");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"h0":"high"}]})").field, "preferences[0].h0");
  EXPECT_EQ(refuse(R"({"type":"edit","planner":"random"})").field, "planner");
  EXPECT_EQ(refuse(R"({"type":"edit","online":true})").field, "online");
  EXPECT_EQ(refuse(R"({"type":"drag","dx":0})").field, "dy");
  EXPECT_EQ(refuse(R"({"type":"seek"})").field, "t");
  EXPECT_EQ(refuse(R"({"type":"save","name":42})").field, "name");
}

TEST(ServeProtocol, RefusesValuesOutOfRange) {
  const Refused dwell = refuse(R"({"type":"edit","stops":[{"x":1,"z":2,"dwell":-1}]})");
  EXPECT_EQ(dwell.field, "stops[0].dwell");
  EXPECT_NE(dwell.why.find("0 .. 3600"), std::string::npos) << dwell.why;
  refuse(R"({"type":"edit","stops":[{"x":1,"z":2,"dwell":1e9}]})");
  refuse(R"({"type":"edit","stops":[{"x":1e300,"z":2}]})");
  refuse(R"({"type":"edit","stops":[]})");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":10,"to":5}]})").field, "preferences[0].to");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"l0":0}]})").field, "preferences[0].l0");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"alpha0":270}]})").field, "preferences[0].alpha0");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"w":[1,-1,1,1]}]})").field, "preferences[0].w[1]");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"h0":-1}]})").field, "preferences[0].h0");
  EXPECT_EQ(refuse(R"({"type":"edit","preferences":[{"from":0,"to":5,"h0":1e9}]})").field, "preferences[0].h0");
  EXPECT_EQ(refuse(R"({"type":"play","speed":0})").field, "speed");
  EXPECT_EQ(refuse(R"({"type":"play","speed":100})").field, "speed");
  EXPECT_EQ(refuse(R"({"type":"seek","t":-1})").field, "t");
  EXPECT_EQ(refuse(R"({"type":"drag","dx":2,"dy":0})").field, "dx");
  EXPECT_EQ(refuse(R"({"type":"drag","dx":0,"dy":-1.5})").field, "dy");
  EXPECT_EQ(refuse(R"({"type":"drag","dx":0,"dy":0,"height":1})").field, "height");
  // Names that could leave the output folder, or hide in it.
  for (const char* name : {"../x", "a/b", ".hidden", "", "x.yaml", "a b", "\\\\x"})
    EXPECT_EQ(refuse(std::string(R"({"type":"save","name":")") + name + "\"}").field, "name") << name;
  EXPECT_EQ(refuse(R"({"type":"save","name":")" + std::string(65, 'a') + "\"}").field, "name");
  // Labels: bounded, no control characters.
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":1,"z":2,"label":")" + std::string(121, 'a') + "\"}]}").field,
            "stops[0].label");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":1,"z":2,"label":"a\nb"}]})").field, "stops[0].label");
  EXPECT_EQ(refuse(R"({"type":"edit","stops":[{"x":1,"z":2,"label":"a\u0007"}]})").field, "stops[0].label");
}

TEST(ServeProtocol, BoundsSizeNestingAndCounts) {
  std::string big = R"({"type":"edit","stops":[{"x":1,"z":2,"label":")" + std::string(kMaxMessageBytes, 'a') + "\"}]}";
  EXPECT_NE(refuse(big).why.find("bytes"), std::string::npos);
  std::string deep = R"({"type":"edit","stops":)";
  for (int k = 0; k < 10000; ++k) deep += "[";
  EXPECT_NE(refuse(deep).why.find("nests"), std::string::npos);
  // Brackets inside a string are text, not nesting.
  accept(R"({"type":"edit","stops":[{"x":1,"z":2,"label":"[[[[[[[[[[[[{{{{{{"}]})");
  std::string many = R"({"type":"edit","stops":[)";
  for (std::size_t k = 0; k <= kMaxStops; ++k) many += std::string(k ? "," : "") + R"({"x":1,"z":2})";
  many += "]}";
  EXPECT_EQ(refuse(many).field, "stops");
  std::string windows = R"({"type":"edit","preferences":[)";
  for (std::size_t k = 0; k <= kMaxPreferences; ++k) windows += std::string(k ? "," : "") + R"({"from":0,"to":1})";
  windows += "]}";
  EXPECT_EQ(refuse(windows).field, "preferences");
}

TEST(ServeProtocol, TourNames) {
  EXPECT_TRUE(validTourName("factory-demo"));
  EXPECT_TRUE(validTourName(std::string(64, 'x')));
  EXPECT_FALSE(validTourName(std::string(65, 'x')));
  EXPECT_FALSE(validTourName(".."));
  EXPECT_FALSE(validTourName("a.b"));
  EXPECT_FALSE(validTourName(""));
}

}  // namespace
}  // namespace tourgen::serve
