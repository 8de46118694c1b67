// Client messages of tourgen serve: parsed and checked before a session sees them (protocol.h).
#include "tourgen/serve/protocol.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "tourgen/base/json_text.h"

namespace tourgen::serve {
namespace {

using Json = nlohmann::json;

struct Refusal {
  std::string field, why;
};

/// A value as quoted in a refusal: at most 40 bytes, cut on a character boundary.
std::string shown(const Json& v) { return clipUtf8(jsonText(v, -1), 40); }

/// The length of the well-formed UTF-8 character at s[i] (1..4), 0 when the bytes there are
/// not one (a stray continuation byte, an overlong form, a surrogate, beyond U+10FFFF, cut).
std::size_t utf8Length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  std::size_t n;
  unsigned lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c == 0xE0) n = 3, lo = 0xA0;
  else if (c >= 0xE1 && c <= 0xEC) n = 3;
  else if (c == 0xED) n = 3, hi = 0x9F;
  else if (c >= 0xEE && c <= 0xEF) n = 3;
  else if (c == 0xF0) n = 4, lo = 0x90;
  else if (c >= 0xF1 && c <= 0xF3) n = 4;
  else if (c == 0xF4) n = 4, hi = 0x8F;
  else return 0;
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

/// The deepest nesting of arrays and objects in `text` (outside strings): bounded before
/// the JSON parser sees it.
int nestingOf(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

void keysOf(const Json& o, const std::string& where, std::initializer_list<const char*> allowed) {
  if (!o.is_object()) throw Refusal{where, "must be an object (got " + shown(o) + ")"};
  for (auto it = o.begin(); it != o.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const std::string key = clipUtf8(it.key(), 40);
      throw Refusal{where.empty() ? key : where + "." + key,
                    "unknown key" + (list.empty() ? std::string(" (this message takes none)") : " (known: " + list + ")")};
    }
  }
}

double number(const Json& o, const char* key, const std::string& where, double lo, double hi) {
  const std::string f = where.empty() ? key : where + "." + key;
  if (!o.contains(key)) throw Refusal{f, "is missing"};
  const Json& v = o.at(key);
  char range[96];
  std::snprintf(range, sizeof range, "must be a number %g .. %g", lo, hi);
  if (!v.is_number()) throw Refusal{f, std::string(range) + " (got " + shown(v) + ")"};
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) throw Refusal{f, std::string(range) + " (got " + shown(v) + ")"};
  return d;
}

std::string text(const Json& v, const std::string& f, std::size_t max_bytes) {
  if (!v.is_string()) throw Refusal{f, "must be text (got " + shown(v) + ")"};
  const std::string s = v.get<std::string>();  // valid UTF-8: the parser checked
  if (s.size() > max_bytes) throw Refusal{f, "must be at most " + std::to_string(max_bytes) + " bytes (got " + std::to_string(s.size()) + ")"};
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7F) throw Refusal{f, "must not hold control characters"};
  return s;
}

std::string choice(const Json& o, const char* key, std::initializer_list<const char*> options) {
  const std::string s = text(o.at(key), key, 32);
  std::string list;
  for (const char* a : options) {
    if (s == a) return s;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  throw Refusal{key, "must be one of " + list + " (got " + shown(o.at(key)) + ")"};
}

void readEdit(const Json& j, ClientMessage& m) {
  keysOf(j, "", {"type", "stops", "start", "preferences", "planner", "online"});
  if (j.contains("stops")) {
    const Json& a = j.at("stops");
    if (!a.is_array()) throw Refusal{"stops", "must be a list of stops"};
    if (a.empty()) throw Refusal{"stops", "must hold at least one stop (a tour goes somewhere)"};
    if (a.size() > kMaxStops) throw Refusal{"stops", "holds " + std::to_string(a.size()) + " stops; at most " + std::to_string(kMaxStops)};
    m.stops.emplace();
    for (std::size_t k = 0; k < a.size(); ++k) {
      const std::string w = "stops[" + std::to_string(k) + "]";
      keysOf(a[k], w, {"x", "z", "dwell", "label"});
      StopEdit s;
      s.x_m = number(a[k], "x", w, -kMaxCoordinateM, kMaxCoordinateM);
      s.z_m = number(a[k], "z", w, -kMaxCoordinateM, kMaxCoordinateM);
      if (a[k].contains("dwell")) s.dwell_s = number(a[k], "dwell", w, 0, 3600);
      if (a[k].contains("label")) s.label = text(a[k].at("label"), w + ".label", kMaxLabelBytes);
      m.stops->push_back(std::move(s));
    }
  }
  if (j.contains("start")) {
    const Json& s = j.at("start");
    keysOf(s, "start", {"x", "z", "heading"});
    StartEdit e;
    e.x_m = number(s, "x", "start", -kMaxCoordinateM, kMaxCoordinateM);
    e.z_m = number(s, "z", "start", -kMaxCoordinateM, kMaxCoordinateM);
    if (s.contains("heading")) e.heading_deg = number(s, "heading", "start", -360, 360), e.heading_given = true;
    m.start = e;
  }
  if (j.contains("preferences")) {
    const Json& a = j.at("preferences");
    if (!a.is_array()) throw Refusal{"preferences", "must be a list of windows"};
    if (a.size() > kMaxPreferences)
      throw Refusal{"preferences", "holds " + std::to_string(a.size()) + " windows; at most " + std::to_string(kMaxPreferences)};
    m.preferences.emplace();
    for (std::size_t k = 0; k < a.size(); ++k) {
      const std::string w = "preferences[" + std::to_string(k) + "]";
      keysOf(a[k], w, {"from", "to", "l0", "alpha0", "h0", "w"});
      PreferenceEdit p;
      p.from_s = number(a[k], "from", w, 0, 1e6);
      p.to_s = number(a[k], "to", w, 0, 1e6);
      if (p.to_s <= p.from_s) throw Refusal{w + ".to", "must be after from (got " + shown(a[k]["from"]) + " .. " + shown(a[k]["to"]) + ")"};
      if (a[k].contains("l0")) p.l0_m = number(a[k], "l0", w, 0.01, 1000);
      if (a[k].contains("alpha0")) p.alpha0_deg = number(a[k], "alpha0", w, -180, 180);
      // h0 and a fifth weight: camera height levels (the session checks h0 against them).
      if (a[k].contains("h0")) p.h0_m = number(a[k], "h0", w, 0, 1000);
      if (a[k].contains("w")) {
        const Json& ws = a[k].at("w");
        if (!ws.is_array() || (ws.size() != 4 && ws.size() != 5))
          throw Refusal{w + ".w", "must be a list of 4 weights [w1, w2, w3, w4], or 5 with camera height levels"};
        for (std::size_t i = 0; i < ws.size(); ++i) {
          const Json one = {{"w", ws[i]}};
          try {
            const double v = number(one, "w", "", 0, 1e6);
            if (i < 4) p.w[i] = v;
            else p.w5 = v;
          } catch (const Refusal& r) {
            throw Refusal{w + ".w[" + std::to_string(i) + "]", r.why};
          }
        }
      }
      m.preferences->push_back(p);
    }
  }
  if (j.contains("planner")) m.planner = choice(j, "planner", {"best-first", "optimal", "reactive"});
  if (j.contains("online"))  // the tour's words (online.mode); "off" is taken for "none"
    m.online = j.at("online") == "off" ? std::string("none") : choice(j, "online", {"none", "safe-path", "viability"});
}

}  // namespace

const char* toString(MessageType t) {
  switch (t) {
    case MessageType::Hello: return "hello";
    case MessageType::Edit: return "edit";
    case MessageType::Plan: return "plan";
    case MessageType::Play: return "play";
    case MessageType::Pause: return "pause";
    case MessageType::Seek: return "seek";
    case MessageType::Speed: return "speed";
    case MessageType::Drag: return "drag";
    case MessageType::DragEnd: return "drag_end";
    case MessageType::Steer: return "steer";
    case MessageType::Key: return "key";
    case MessageType::Save: return "save";
    case MessageType::Render: return "render";
  }
  return "?";
}

bool validTourName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

bool validUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t n = utf8Length(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string clipUtf8(std::string_view s, std::size_t max_bytes) {
  // Characters are copied while they fit; `fits` remembers where the text can end with
  // "..." after it, should the rest not fit.
  const std::size_t keep = max_bytes >= 3 ? max_bytes - 3 : 0;
  std::string out;
  std::size_t fits = 0;
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8Length(s, i);
    if (n == 0) out += '?', i += 1;  // an ill-formed byte becomes one '?'
    else out.append(s.substr(i, n)), i += n;
    if (out.size() <= keep) fits = out.size();
    if (out.size() > max_bytes) {
      out.resize(fits);
      return out + "...";
    }
  }
  return out;
}

std::string errorReply(std::string_view message, std::string_view field) {
  Json j = {{"type", "error"}, {"message", clipUtf8(message, 400)}};
  if (!field.empty()) j["field"] = clipUtf8(field, 120);
  return jsonText(j, -1);
}

std::optional<ClientMessage> parseClientMessage(std::string_view text_in, std::string& why, std::string& field) {
  why.clear(), field.clear();
  if (text_in.size() > kMaxMessageBytes) {
    why = "the message is " + std::to_string(text_in.size()) + " bytes; at most " + std::to_string(kMaxMessageBytes);
    return std::nullopt;
  }
  if (nestingOf(text_in) > kMaxNesting) {
    why = "the message nests more than " + std::to_string(kMaxNesting) + " lists and objects";
    return std::nullopt;
  }
  Json j;
  try {
    j = Json::parse(text_in.begin(), text_in.end());
  } catch (const Json::exception& e) {
    // The parser's message quotes the bytes it last read: made well-formed and cut on a
    // character boundary before it goes into a reply.
    why = clipUtf8(std::string("not JSON: ") + e.what(), 200);
    return std::nullopt;
  }
  if (!j.is_object()) {
    why = "a message must be a JSON object with a \"type\"";
    return std::nullopt;
  }
  if (!j.contains("type") || !j.at("type").is_string()) {
    why = "a message needs a \"type\" (text)", field = "type";
    return std::nullopt;
  }
  static const MessageType all[] = {MessageType::Hello, MessageType::Edit,  MessageType::Plan,    MessageType::Play,
                                    MessageType::Pause, MessageType::Seek,  MessageType::Speed,   MessageType::Drag,
                                    MessageType::DragEnd, MessageType::Steer, MessageType::Key, MessageType::Save,
                                    MessageType::Render};
  const std::string type = j.at("type").get<std::string>();
  ClientMessage m;
  bool known = false;
  for (MessageType t : all)
    if (type == toString(t)) m.type = t, known = true;
  if (!known) {
    why = "unknown message type " + shown(j.at("type")), field = "type";
    return std::nullopt;
  }
  try {
    switch (m.type) {
      case MessageType::Hello:
      case MessageType::Plan:
      case MessageType::Pause:
      case MessageType::DragEnd:
      case MessageType::Render:
        keysOf(j, "", {"type"});
        break;
      case MessageType::Edit:
        readEdit(j, m);
        break;
      case MessageType::Play:
        keysOf(j, "", {"type", "speed"});
        if (j.contains("speed")) m.speed = number(j, "speed", "", 0.1, 8);
        break;
      case MessageType::Seek:
        keysOf(j, "", {"type", "t"});
        m.t_s = number(j, "t", "", 0, 1e6);
        break;
      case MessageType::Speed:
        keysOf(j, "", {"type", "value"});
        m.speed = number(j, "value", "", 0.1, 8);
        break;
      case MessageType::Drag:
        keysOf(j, "", {"type", "dx", "dy", "height"});
        m.dx = number(j, "dx", "", -1, 1), m.dy = number(j, "dy", "", -1, 1);
        if (j.contains("height")) {
          if (!j.at("height").is_boolean()) throw Refusal{"height", "must be true or false"};
          m.height = j.at("height").get<bool>();
        }
        break;
      case MessageType::Steer:
        keysOf(j, "", {"type", "on"});
        if (!j.contains("on") || !j.at("on").is_boolean()) throw Refusal{"on", "must be true or false"};
        m.on = j.at("on").get<bool>();
        break;
      case MessageType::Key:
        keysOf(j, "", {"type", "forward", "turn"});
        m.forward = number(j, "forward", "", -1, 1), m.turn = number(j, "turn", "", -1, 1);
        break;
      case MessageType::Save:
        keysOf(j, "", {"type", "name"});
        if (j.contains("name")) {
          m.name = text(j.at("name"), "name", 64);
          if (!validTourName(m.name)) throw Refusal{"name", "must be 1..64 letters, digits, _ or - (got " + shown(j.at("name")) + ")"};
        }
        break;
    }
  } catch (const Refusal& r) {
    field = r.field, why = (r.field.empty() ? "" : r.field + ": ") + r.why;
    return std::nullopt;
  } catch (const Json::exception& e) {  // a type mismatch the checks above missed: still a refusal
    why = clipUtf8(std::string("malformed message: ") + e.what(), 200);
    return std::nullopt;
  }
  return m;
}

}  // namespace tourgen::serve
