// The firmware's command reader against the host's parser (imu_board::parseCommand):
// the same verdict on every command, frames split and joined as the line delivers them.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "firmware/command_reader.h"
#include "imu_board_driver/command_parser.h"

namespace firmware {
namespace {

// Feeds text (with CR LF) and returns the events.
std::vector<CommandReader::Event> feedAll(CommandReader& r, const std::string& text, uint32_t t0 = 0) {
  std::vector<CommandReader::Event> events;
  uint32_t t = t0;
  for (char c : text) {
    const auto e = r.feed(c, t += 10);
    if (e != CommandReader::Event::kNone) events.push_back(e);
  }
  const auto e = r.poll(t + CommandReader::kQuietUs + 1);
  if (e != CommandReader::Event::kNone) events.push_back(e);
  return events;
}

TEST(CommandReader, SameVerdictsAsTheHostParser) {
  const std::vector<std::string> frames = {
      "$CPR1*", "$CPR2*", "$CPR3*", "$CPR0*", "$CPR4*", "$CPG600*", "$CPG1*", "$CPG100000*", "$CPG100001*",
      "$CPG0*", "$CPS1*", "$CPS0*", "$CPS2*", "$CPX1*", "$CPR*", "$CPRa*", "$CP*", "$PCR1*", "$CCR1*",
      "$CPG600*3A", "$CPG600*62", "$CPG600*00", "$CPS1*4F", "$CPS1*71", "$CPS1*ZZ", "$CPS1*4", "$CPG99999999999*", "$CPR1 *"};
  for (const std::string& f : frames) {
    imu_board::Command host;
    std::string error;
    const bool host_ok = imu_board::parseCommand(f, host, error);
    CommandReader r;
    const auto events = feedAll(r, f);
    ASSERT_EQ(events.size(), 1u) << f;
    const bool fw_ok = events[0] == CommandReader::Event::kCommand;
    EXPECT_EQ(fw_ok, host_ok) << f << " host: " << error;
    if (fw_ok && host_ok) {
      EXPECT_EQ(r.command().code, host.code) << f;
      EXPECT_EQ(r.command().arg, host.arg) << f;
    }
  }
}

TEST(CommandReader, TheDriversEncodedCommandsAreAccepted) {
  // encodeCommand with and without checksum, CR LF (the driver's ~send_frame path).
  for (bool checksum : {false, true}) {
    for (const imu_board::Command c : {imu_board::Command{'S', 1}, imu_board::Command{'G', 600},
                                       imu_board::Command{'R', 3}}) {
      char buf[64];
      const size_t n = imu_board::encodeCommand(c, buf, sizeof buf, checksum, true);
      CommandReader r;
      const auto events = feedAll(r, std::string(buf, n));
      ASSERT_EQ(events.size(), 1u);
      EXPECT_EQ(events[0], CommandReader::Event::kCommand);
      EXPECT_EQ(r.command().code, c.code);
      EXPECT_EQ(r.command().arg, c.arg);
    }
  }
}

TEST(CommandReader, BackToBackFramesNoiseAndOverlongFrames) {
  CommandReader r;
  // Two frames without CR LF, noise before them: both taken, noise counted.
  auto e = feedAll(r, "xx$CPS1*$CPR2*");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(r.commands(), 2u);
  EXPECT_EQ(r.skippedBytes(), 2u);
  // A frame of 300 bytes: refused as too long; the next one still works.
  e = feedAll(r, "$CP" + std::string(300, 'G') + "*\r\n$CPS0*\r\n");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], CommandReader::Event::kError);
  EXPECT_EQ(r.error(), CommandError::kTooLong);
  EXPECT_EQ(e[1], CommandReader::Event::kCommand);
  // A control byte inside a frame.
  e = feedAll(r, std::string("$CPS\x01" "1*\r\n"));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(r.error(), CommandError::kBadByte);
}

TEST(CommandReader, FrameWithoutTerminatorEndsAfterAQuietLine) {
  CommandReader r;
  uint32_t t = 0;
  for (char c : std::string("$CPS1*")) EXPECT_EQ(r.feed(c, t += 10), CommandReader::Event::kNone);
  EXPECT_EQ(r.poll(t + 100), CommandReader::Event::kNone);  // still within the quiet time
  EXPECT_EQ(r.poll(t + CommandReader::kQuietUs), CommandReader::Event::kCommand);
}

}  // namespace
}  // namespace firmware
