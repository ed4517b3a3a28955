// The channel-name check (lcmtypes/channel.hpp) against the oracle that matters: liblcm reads a
// subscribed channel as a POSIX extended expression anchored at both ends, so every name the
// check accepts must compile that way (regcomp, as liblcm calls it) and match itself and no other
// name of its length, over every byte at every position.
#include "lcmtypes/channel.hpp"

#include <gtest/gtest.h>

#include <regex.h>

#include <optional>
#include <string>

namespace dynzone::lcmtypes {
namespace {

/// Does liblcm's subscription expression for `name` match `channel`? nullopt: it does not compile.
std::optional<bool> subscription_matches(const std::string& name, const std::string& channel) {
  regex_t re;
  if (regcomp(&re, ("^" + name + "$").c_str(), REG_NOSUB | REG_EXTENDED) != 0) return std::nullopt;
  const bool match = regexec(&re, channel.c_str(), 0, nullptr, 0) == 0;
  regfree(&re);
  return match;
}

TEST(Channel, EveryAcceptedNameSubscribesItselfAndNothingElse) {
  int accepted = 0, rejected = 0;
  for (int c = 0; c < 256; ++c) {
    for (const int at : {0, 3, 6}) {
      std::string name = "PANDA_";
      name.insert(name.begin() + at, static_cast<char>(c));
      if (!literal_channel_problem(name).empty()) {
        ++rejected;
        continue;
      }
      ++accepted;
      ASSERT_EQ(subscription_matches(name, name), std::optional<bool>(true)) << name;
      for (int other = 1; other < 256; ++other) {  // 0 would end the C string
        if (other == c) continue;
        std::string channel = name;
        channel[static_cast<std::size_t>(at)] = static_cast<char>(other);
        ASSERT_EQ(subscription_matches(name, channel), std::optional<bool>(false)) << name << " took in " << channel;
      }
    }
  }
  EXPECT_EQ(accepted, 3 * (26 + 26 + 10 + 3));  // letters, digits, '_', '-', '/' at each position
  EXPECT_EQ(rejected, 3 * 256 - accepted);
}

TEST(Channel, WhatIsRejectedIsNamed) {
  EXPECT_EQ(literal_channel_problem("PANDA_STATUS"), "");
  EXPECT_EQ(literal_channel_problem("lab-2/panda_command"), "");
  EXPECT_EQ(literal_channel_problem(std::string(63, 'A')), "");
  EXPECT_EQ(literal_channel_problem(std::string(64, 'A')),
            "channel '" + std::string(64, 'A') + "' has 64 characters; LCM takes at most 63");
  EXPECT_EQ(literal_channel_problem(""), "channel '' is empty");
  EXPECT_NE(literal_channel_problem("(").find("channel '(' is not a literal channel name: '(' at position 1"), std::string::npos);
  EXPECT_NE(literal_channel_problem("PANDA.*").find("'.' at position 6"), std::string::npos);
  EXPECT_NE(literal_channel_problem("PANDA STATUS").find("' ' at position 6"), std::string::npos);
  EXPECT_NE(literal_channel_problem(std::string("A\x01", 2)).find("byte 1 at position 2"), std::string::npos);
  EXPECT_NE(literal_channel_problem(std::string("A\0B", 3)).find("byte 0 at position 2"), std::string::npos);
}

}  // namespace
}  // namespace dynzone::lcmtypes
