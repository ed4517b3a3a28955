#pragma once

// The name of one LCM channel, checked before it is subscribed.
//
// liblcm's lcm_subscribe() reads its channel argument as a POSIX extended regular expression,
// anchored at both ends ([lcm] in docs/references.md). A channel that should carry exactly one
// message type (the robot's status and commands, the skeleton lists) must therefore be a literal
// name: with a metacharacter it would also take in other channels, and a malformed expression
// makes liblcm fail (leaking the copy of the name it made). liblcm also refuses to publish on a
// name longer than LCM_MAX_CHANNEL_NAME_LENGTH (63) characters.
//
// Thread safety: a pure function; safe from any thread.

#include <string>
#include <string_view>

namespace dynzone::lcmtypes {

/// "" when `name` is 1 to 63 characters, each a letter, a digit, '_', '-' or '/'; otherwise a
/// one-line reason that starts "channel '<name>' " and names what is wrong (the first character
/// that is not allowed), for the caller to prefix with the channel's role ("the status ").
std::string literal_channel_problem(std::string_view name);

}  // namespace dynzone::lcmtypes
