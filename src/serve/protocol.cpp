// Client messages of tourgen serve: parsed and checked before a session sees them (protocol.h).
#include "tourgen/serve/protocol.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

namespace tourgen::serve {
namespace {

using Json = nlohmann::json;

struct Refusal {
  std::string field, why;
};

std::string shown(const Json& v) {
  std::string s = v.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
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
      const std::string key = it.key().size() > 40 ? it.key().substr(0, 37) + "..." : it.key();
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
      keysOf(a[k], w, {"from", "to", "l0", "alpha0", "w"});
      PreferenceEdit p;
      p.from_s = number(a[k], "from", w, 0, 1e6);
      p.to_s = number(a[k], "to", w, 0, 1e6);
      if (p.to_s <= p.from_s) throw Refusal{w + ".to", "must be after from (got " + shown(a[k]["from"]) + " .. " + shown(a[k]["to"]) + ")"};
      if (a[k].contains("l0")) p.l0_m = number(a[k], "l0", w, 0.01, 1000);
      if (a[k].contains("alpha0")) p.alpha0_deg = number(a[k], "alpha0", w, -180, 180);
      if (a[k].contains("w")) {
        const Json& ws = a[k].at("w");
        if (!ws.is_array() || ws.size() != 4) throw Refusal{w + ".w", "must be a list of 4 weights [w1, w2, w3, w4]"};
        for (int i = 0; i < 4; ++i) {
          const Json one = {{"w", ws[static_cast<std::size_t>(i)]}};
          try {
            p.w[i] = number(one, "w", "", 0, 1e6);
          } catch (const Refusal& r) {
            throw Refusal{w + ".w[" + std::to_string(i) + "]", r.why};
          }
        }
      }
      m.preferences->push_back(p);
    }
  }
  if (j.contains("planner")) m.planner = choice(j, "planner", {"best-first", "optimal", "reactive"});
  if (j.contains("online")) m.online = choice(j, "online", {"off", "safe-path", "viability"});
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
    why = std::string("not JSON: ") + e.what();
    if (why.size() > 200) why = why.substr(0, 197) + "...";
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
        keysOf(j, "", {"type", "dx", "dy"});
        m.dx = number(j, "dx", "", -1, 1), m.dy = number(j, "dy", "", -1, 1);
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
    why = std::string("malformed message: ") + e.what();
    return std::nullopt;
  }
  return m;
}

}  // namespace tourgen::serve
