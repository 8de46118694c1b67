#pragma once
// Internal: Coin's error and warning messages (it gives them to global handlers), each with
// the line it names, collected while one file is read or its graph walked.
#include <string>
#include <vector>

namespace tourgen {

struct CoinMessage {
  bool is_error;
  int line;  ///< 0: Coin named none
  std::string text;
};

/// Where Coin's handlers put its messages: those of the innermost MessageScope; null
/// outside every scope (the messages are dropped).
extern std::vector<CoinMessage>* g_messages;

/// RAII: collect Coin's messages while reading one file.
struct MessageScope {
  std::vector<CoinMessage> messages;
  std::vector<CoinMessage>* previous;
  MessageScope() : previous(g_messages) { g_messages = &messages; }
  ~MessageScope() { g_messages = previous; }
};

/// The line Coin names in its text: its "Occurred at line N", else the first "line N";
/// 0 when none fits an int.
int lineOf(const std::string& s);

/// Coin's text minus its "Coin read error: " prefix and location suffix; its
/// "Could not find 'X' in any of the following directories …" said shortly.
std::string cleanCoinText(std::string s);

/// Sends Coin's read errors, debug errors and other errors to g_messages (a missing image
/// of a VRML 1.0 / Inventor texture as a warning, a missing ImageTexture's not at all:
/// the reader words those itself). Once, from initCoin().
void installCoinMessageHandlers();

}  // namespace tourgen
