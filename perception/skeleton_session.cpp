#include "perception/skeleton_session.hpp"

#include "lcmtypes/checked_decode.hpp"
#include "perception/skeleton_lcm.hpp"

#include <cinttypes>
#include <cstdio>

namespace dynzone::perception {
namespace {

std::string at_event(const LogEvent& e) {
  return "event " + std::to_string(e.event_number) + " at byte " + std::to_string(e.offset) + ": ";
}

}  // namespace

SkeletonSession load_skeleton_session(std::span<const std::uint8_t> log, std::string_view channel, const SkeletonLimits& limits) {
  SkeletonSession session;
  SessionLoadStats& st = session.stats;
  const auto note = [&st](const std::string& what) {
    if (st.first_problem.empty()) st.first_problem = what;
  };
  const std::uint64_t skeleton_fingerprint = skeleton_list_fingerprint();
  LogReader reader(log);
  SessionSkeletons entry;
  while (const std::optional<LogEvent> e = reader.next()) {
    if (e->channel != channel) {
      ++st.other_channel_events;
      continue;
    }
    const std::uint64_t fingerprint = lcmtypes::fingerprint_of(e->data);
    if (fingerprint != skeleton_fingerprint) {
      ++st.unknown_fingerprints;
      char text[96];
      const std::string_view known = lcmtypes::type_name_of(fingerprint);
      std::snprintf(text, sizeof text, "fingerprint 0x%016" PRIx64 " (%s) is not hrc.human_skeleton_list_t", fingerprint,
                    known.empty() ? "unknown type" : std::string(known).c_str());
      note(at_event(*e) + text);
      continue;
    }
    if (const SkeletonDecode d = decode_skeleton_list(e->data, entry.list); !d.ok) {
      ++st.decode_errors;
      note(at_event(*e) + d.error);
      continue;
    }
    if (const SkeletonCheck c = check_skeletons(entry.list, limits); !c.ok()) {
      st.rejected.add(c.reason);
      note(at_event(*e) + c.describe(limits));
      continue;
    }
    entry.log_utime_us = e->timestamp_us;
    session.skeletons.push_back(entry);
  }
  st.log = reader.stats();
  return session;
}

}  // namespace dynzone::perception
