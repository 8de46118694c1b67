#pragma once
// The messages between the page and `tourgen serve` (a WebSocket, one JSON object per text
// message; frames as binary messages). Every client message is parsed and checked here,
// before a session sees it: a message is either one ClientMessage with every field in
// range, or refused with one reason naming the field. Pure functions, no I/O.
//
// Client -> server ("type" and the fields; every other key is refused):
//   hello                                  the tour, the map and the limits
//   edit   {stops?, start?, preferences?, planner?, online?}   replaces those parts of the tour
//          stops: [{x, z, dwell?, label?}] (world metres, seconds), at most kMaxStops
//          start: {x, z, heading?}          heading in degrees
//          preferences: [{from, to, l0?, alpha0?, h0?, w?: [w1, w2, w3, w4, w5?]}], at most
//                  kMaxPreferences; h0 (0 .. 1000 m) and w5 only with camera height levels (the
//                  session refuses them otherwise, and an h0 outside the levels, at its field)
//          planner: "best-first" | "optimal" | "reactive"
//          online: "none" | "safe-path" | "viability"   (the drag's executor during playback;
//                  the tour's online.mode; "off" is taken for "none")
//   plan                                   plans the tour as edited (the pipeline of `tourgen plan`)
//   play   {speed?}                        plays from the current time (speed 0.1 .. 8)
//   pause | seek {t} | speed {value}
//   drag   {dx, dy, height?}               the drag's offset from where it began, in picture
//                                          widths and heights (-1 .. 1): right = farther, up = more alpha;
//                                          height: true (Shift held) makes up = higher instead of alpha
//                                          (camera height levels)
//   drag_end
//   steer  {on}                            steering: the arrow keys walk the guide, unknown in
//                                          advance; the camera follows with the receding planner
//   key    {forward, turn}                 the keys held: forward -1 .. 1 (back .. ahead), turn
//                                          -1 .. 1 (right .. left)
//   save   {name?}                         writes OUT/<name>.yaml ([A-Za-z0-9_-], 1..64 characters)
//   render                                 `tourgen run` of the saved tour in the background
// Server -> client: {"type": "error", "message", "field"?} for a refused message, and the
// replies each handler documents (session.h).
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tourgen/pipeline/tour_edit.h"

namespace tourgen::serve {

inline constexpr std::size_t kMaxMessageBytes = 64 * 1024;  ///< a longer message closes the connection
inline constexpr int kMaxNesting = 6;                      ///< arrays and objects inside each other
inline constexpr std::size_t kMaxStops = 64;
inline constexpr std::size_t kMaxPreferences = 64;
inline constexpr std::size_t kMaxLabelBytes = 120;
inline constexpr double kMaxCoordinateM = 1e5;             ///< |x|, |z| (the planner checks the map)

enum class MessageType { Hello, Edit, Plan, Play, Pause, Seek, Speed, Drag, DragEnd, Steer, Key, Save, Render };
const char* toString(MessageType t);

// An edit message's parts are the live tour's (pipeline/tour_edit.h).
using StopEdit = TourEdit::Stop;
using StartEdit = TourEdit::Start;
using PreferenceEdit = TourEdit::Preference;

struct ClientMessage {
  MessageType type = MessageType::Hello;
  // edit: each part is replaced only when given
  std::optional<std::vector<StopEdit>> stops;
  std::optional<StartEdit> start;
  std::optional<std::vector<PreferenceEdit>> preferences;
  std::optional<std::string> planner, online;
  // play, seek, speed, drag, steer, key, save
  double speed = 1, t_s = 0;
  double dx = 0, dy = 0;
  bool height = false;  ///< drag: the vertical offset pushes the camera's height, not alpha
  bool on = false;
  double forward = 0, turn = 0;
  std::string name;
};

/// Parses one text message. nullopt with `why` ("stops[2].dwell: must be a number 0 .. 3600
/// (got -1)") and `field` ("stops[2].dwell", "" when the message as a whole is wrong) when it
/// is not valid JSON, too long or too deep, has an unknown type, an unknown key, a value of
/// the wrong type or out of range.
std::optional<ClientMessage> parseClientMessage(std::string_view text, std::string& why, std::string& field);

/// Whether `name` may name a saved tour: 1..64 of [A-Za-z0-9_-].
bool validTourName(const std::string& name);

/// Whether `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF).
bool validUtf8(std::string_view s);
/// `s` made fit to quote in a reply: every ill-formed byte replaced by '?', and when it is
/// longer than `max_bytes`, cut on a character boundary and ended with "..." (the result is
/// at most max_bytes long, max_bytes >= 3). Always well-formed UTF-8.
std::string clipUtf8(std::string_view s, std::size_t max_bytes);

/// The error reply {"type":"error","message","field"?} as sent: well-formed UTF-8 and valid
/// JSON whatever bytes `message` and `field` hold (clipped as clipUtf8, message to 400 bytes,
/// field to 120). Never throws for any input.
std::string errorReply(std::string_view message, std::string_view field);

}  // namespace tourgen::serve
