// Delimiting and validation rules of board-protocol.md section 1, streaming behaviour.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"

using imu_board::DecoderConfig;
using imu_board::DecoderCounters;
using imu_board::Frame;
using imu_board::FrameDecoder;

namespace {

struct Decoded {
  std::vector<Frame> frames;
  DecoderCounters counters;
};

Decoded decodeWhole(const std::string& s, const DecoderConfig& config = DecoderConfig()) {
  FrameDecoder d(config);
  Decoded r;
  d.feed(s.data(), s.size(), r.frames);
  d.finish(r.frames);
  r.counters = d.counters();
  return r;
}

std::vector<std::string> payloads(const std::vector<Frame>& frames) {
  std::vector<std::string> out;
  for (const auto& f : frames) out.push_back(std::string(1, f.code) + std::string(f.payload_view()));
  return out;
}

std::string withChecksum(const std::string& inner, bool lower = false) {
  unsigned sum = 0;
  for (char c : inner) sum ^= static_cast<unsigned char>(c);
  char hex[3];
  std::snprintf(hex, sizeof(hex), lower ? "%02x" : "%02X", sum);
  return "$" + inner + "*" + hex;
}

const char kSession[] =
    "$PCL streaming 400Hz*\r\n"
    "$PCDts:1000250,n:1,ax:-3,ay:12,az:256,gx:-21,gy:4,gz:9,mx:-183,my:77,mz:-402,*\r\n"
    "$PCDts:1002750,n:2,ax:-2,ay:11,az:257,gx:-20,gy:5,gz:9,*\r\n"
    "$PCG$GPGGA,085032.00,5355.17581,N,02730.04649,E,1,04,17.30,267.5,M,25.0,M,,*65*\r\n"
    "$PCDts:1005250,n:3,ax:-3,ay:12,az:256,gx:-21,gy:4,gz:10,p:101325,t:231,*\r\n"
    "$PCEBMP085 not found*\r\n";

}  // namespace

TEST(FrameDecoder, ProtocolExampleSession) {
  const Decoded r = decodeWhole(kSession);
  ASSERT_EQ(r.frames.size(), 6u);
  EXPECT_EQ(r.counters.frames_dropped, 0u);
  EXPECT_EQ(r.counters.bytes_skipped, 0u);
  EXPECT_EQ(r.frames[0].code, 'L');
  EXPECT_EQ(r.frames[0].payload_view(), " streaming 400Hz");
  EXPECT_EQ(r.frames[1].dst, 'P');
  EXPECT_EQ(r.frames[1].src, 'C');
  EXPECT_EQ(r.frames[1].code, 'D');
  EXPECT_EQ(r.frames[1].payload_view(),
            "ts:1000250,n:1,ax:-3,ay:12,az:256,gx:-21,gy:4,gz:9,mx:-183,my:77,mz:-402,");
  EXPECT_EQ(r.frames[3].code, 'G');
  EXPECT_EQ(r.frames[3].payload_view(),
            "$GPGGA,085032.00,5355.17581,N,02730.04649,E,1,04,17.30,267.5,M,25.0,M,,*65");
  EXPECT_FALSE(r.frames[3].had_checksum);
  EXPECT_EQ(r.frames[5].code, 'E');
  EXPECT_EQ(r.frames[5].payload_view(), "BMP085 not found");

  // The data frames with their fields, through parseData.
  FrameDecoder d;
  std::vector<Frame> frames;
  d.feed(kSession, sizeof(kSession) - 1, frames);
  imu_board::DataFields f;
  ASSERT_TRUE(d.parseData(frames[4], f));
  EXPECT_EQ(f.get(imu_board::FieldId::p), 101325);
  EXPECT_EQ(f.get(imu_board::FieldId::t), 231);
  EXPECT_FALSE(f.has(imu_board::FieldId::mx));
  EXPECT_FALSE(d.parseData(frames[0], f));
}

TEST(FrameDecoder, ThesisExampleWithAnyDestination) {
  DecoderConfig any;
  any.accept_dst = '\0';
  const Decoded r = decodeWhole("$ABG12*", any);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].dst, 'A');
  EXPECT_EQ(r.frames[0].src, 'B');
  EXPECT_EQ(r.frames[0].code, 'G');
  EXPECT_EQ(r.frames[0].payload_view(), "12");
}

TEST(FrameDecoder, EndsAtLastStarBeforeLineEnd) {
  // Stars inside the payload do not end the frame when CR/LF follows.
  const Decoded r = decodeWhole("$PCLa*b*c*\r\n$PCLx*\n$PCLy*\r");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"La*b*c", "Lx", "Ly"}));
  EXPECT_EQ(r.counters.frames_dropped, 0u);
}

TEST(FrameDecoder, EndsWithoutLineEnd) {
  // '*' then '$'; "*HH" then '$'; "*HH" then end of input; '*' then end of input.
  const std::string a = withChecksum("PCLone");
  const std::string b = withChecksum("PCLthree");
  const Decoded r = decodeWhole("$PCLzero*" + a + "$PCLtwo*" + b);
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"Lzero", "Lone", "Ltwo", "Lthree"}));
  EXPECT_TRUE(r.frames[1].had_checksum);
  EXPECT_TRUE(r.frames[3].had_checksum);
  EXPECT_EQ(r.counters.frames_dropped, 0u);
  const Decoded s = decodeWhole("$PCLend*");
  EXPECT_EQ(payloads(s.frames), (std::vector<std::string>{"Lend"}));
}

TEST(FrameDecoder, FrameEndingInStarHexWaitsForFinish) {
  FrameDecoder d;
  std::vector<Frame> out;
  const std::string s = withChecksum("PCLx");
  d.feed(s.data(), s.size(), out);
  EXPECT_TRUE(out.empty());  // could still be payload: only end of input decides
  d.finish(out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].had_checksum);
}

TEST(FrameDecoder, GpsFrameCarriesNmeaSentence) {
  const std::string nmea = "$GPRMC,085032.00,A,5355.17581,N,02730.04649,E,0.1,,141226,,,A*6C";
  // With CR LF, with '$' of the next frame right after, with its own checksum.
  const Decoded r = decodeWhole("$PCG" + nmea + "*\r\n$PCG" + nmea + "*$PCLx*\r\n" +
                                withChecksum("PCG" + nmea) + "\r\n");
  ASSERT_EQ(r.frames.size(), 4u) << r.counters.frames_dropped;
  EXPECT_EQ(r.frames[0].payload_view(), nmea);
  EXPECT_EQ(r.frames[1].payload_view(), nmea);
  EXPECT_EQ(r.frames[2].payload_view(), "x");
  EXPECT_EQ(r.frames[3].payload_view(), nmea);
  EXPECT_TRUE(r.frames[3].had_checksum);
}

TEST(FrameDecoder, DollarInsideFrameStartsNewFrame) {
  // A '$' other than the first payload byte of a G frame: the interrupted frame is
  // dropped as truncated and the new one decodes.
  const Decoded r = decodeWhole("$PCDts:1,ax$PCDts:2,*\r\n$PCG$GPGGA,08$PCLok*\r\n");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"Dts:2,", "Lok"}));
  EXPECT_EQ(r.counters.truncated, 2u);
  EXPECT_EQ(r.counters.frames_dropped, 2u);
  // Towards the board, G is gather: a '$' after it is not an NMEA sentence.
  DecoderConfig board;
  board.accept_dst = 'C';
  const Decoded b = decodeWhole("$CPG$CPS1*", board);
  EXPECT_EQ(payloads(b.frames), (std::vector<std::string>{"S1"}));
  EXPECT_EQ(b.counters.truncated, 1u);
}

TEST(FrameDecoder, ChecksumEitherCaseAndMismatch) {
  // A payload whose checksum has a letter digit, so that upper and lower case differ.
  std::string inner;
  for (int i = 0;; ++i) {
    inner = "PCLhello " + std::to_string(i);
    const std::string hh = withChecksum(inner).substr(inner.size() + 2);
    if (hh.find_first_of("ABCDEF") != std::string::npos) break;
  }
  const std::string upper = withChecksum(inner, false);
  const std::string lower = withChecksum(inner, true);
  ASSERT_NE(upper, lower);
  const Decoded r = decodeWhole(upper + "\r\n" + lower + "\r\n");
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_TRUE(r.frames[0].had_checksum);
  EXPECT_TRUE(r.frames[1].had_checksum);
  EXPECT_EQ(r.counters.frames_dropped, 0u);

  std::string bad = upper;
  bad[bad.size() - 1] = bad[bad.size() - 1] == '0' ? '1' : '0';
  const Decoded m = decodeWhole(bad + "\r\n$PCLnext*\r\n");
  EXPECT_EQ(payloads(m.frames), (std::vector<std::string>{"Lnext"}));
  EXPECT_EQ(m.counters.bad_checksum, 1u);
  EXPECT_EQ(m.counters.checksum_errors, 1u);
  EXPECT_EQ(m.counters.frames_dropped, 1u);
}

TEST(FrameDecoder, JunkAfterLastStarIsMalformed) {
  const Decoded r = decodeWhole("$PCLx*1\r\n$PCLx*123\r\n$PCLx*zz\r\n$PCLok*\r\n");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"Lok"}));
  EXPECT_EQ(r.counters.malformed, 3u);
}

TEST(FrameDecoder, TooShortHeaderIsMalformed) {
  const Decoded r = decodeWhole("$PC*\r\n$*$P*\r\n$PCL*\r\n");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"L"}));
  EXPECT_EQ(r.counters.malformed, 3u);
}

TEST(FrameDecoder, NoStarBeforeLineEndIsTruncated) {
  const Decoded r = decodeWhole("$PCDts:1,ax:2\r\n$PCLok*\r\n$PCLcut");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"Lok"}));
  EXPECT_EQ(r.counters.truncated, 2u);  // the first and the one cut by end of input
}

TEST(FrameDecoder, LengthCap) {
  // 240 payload bytes decode (frame 245 bytes; 247 with checksum).
  const std::string p240(240, 'a');
  const Decoded ok = decodeWhole("$PCL" + p240 + "*\r\n" + withChecksum("PCL" + p240) + "\r\n");
  ASSERT_EQ(ok.frames.size(), 2u);
  EXPECT_EQ(ok.frames[0].payload_len, 240);
  // 241 payload bytes: under 256 but over the payload limit.
  const Decoded p241 = decodeWhole("$PCL" + std::string(241, 'a') + "*\r\n");
  EXPECT_TRUE(p241.frames.empty());
  EXPECT_EQ(p241.counters.too_long, 1u);
  // Over 256 bytes without an end: dropped as too long, the next frame still decodes.
  const Decoded r = decodeWhole("$PCL" + std::string(400, 'b') + "$PCLnext*\r\n");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"Lnext"}));
  EXPECT_EQ(r.counters.too_long, 1u);
  EXPECT_EQ(r.counters.frames_dropped, 1u);
}

TEST(FrameDecoder, BadByteDropsFrameAndResyncsAtNextDollar) {
  std::string s = "$PCDts:1,a\x01x:2,*$PCLnext*\r\n$PCLx\xc3\xa9*\r\n$PCLlast*\r\n";
  const Decoded r = decodeWhole(s);
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"Lnext", "Llast"}));
  EXPECT_EQ(r.counters.bad_byte, 2u);
  EXPECT_EQ(r.counters.frames_dropped, 2u);
}

TEST(FrameDecoder, WrongDestinationAndUnknownCode) {
  const Decoded r = decodeWhole("$CPS1*\r\n$XCDa:1*\r\n$PCQhello*\r\n$PCRx*\r\n$PCDts:1,*\r\n");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"Dts:1,"}));
  EXPECT_EQ(r.counters.wrong_destination, 2u);
  EXPECT_EQ(r.counters.unknown_code, 2u);  // Q is no code; R is a command, not to the host
  DecoderConfig board;
  board.accept_dst = 'C';
  const Decoded b = decodeWhole("$CPR1*$CPG600*$CPS0*$CPD1*$PCDts:1*", board);
  EXPECT_EQ(payloads(b.frames), (std::vector<std::string>{"R1", "G600", "S0"}));
  EXPECT_EQ(b.counters.unknown_code, 1u);
  EXPECT_EQ(b.counters.wrong_destination, 1u);
}

TEST(FrameDecoder, BytesBetweenFramesAreSkippedAndCounted) {
  const Decoded r = decodeWhole("x:1,ay:2,*\r\nnoise$PCLa*\r\n\r\n  $PCLb*\r\n");
  EXPECT_EQ(payloads(r.frames), (std::vector<std::string>{"La", "Lb"}));
  EXPECT_EQ(r.counters.bytes_skipped, std::string("x:1,ay:2,*noise  ").size());
}

TEST(FrameDecoder, LostLineEndCostsAtMostOneFrame) {
  // Remove each CR LF of a stream in turn (and a CR LF plus the start of the next
  // frame's text up to its '$' cannot happen: the '$' is what resynchronises).
  std::string stream;
  for (int i = 0; i < 20; ++i) {
    stream += "$PCDts:" + std::to_string(1000 + i) + ",n:" + std::to_string(i) + ",ax:-3,*\r\n";
  }
  const size_t total = 20;
  size_t pos = 0;
  while ((pos = stream.find("\r\n", pos)) != std::string::npos) {
    std::string lost = stream;
    lost.erase(pos, 2);
    EXPECT_GE(decodeWhole(lost).frames.size(), total - 1) << "CR LF at " << pos;
    // Also a frame cut short (its tail and CR LF lost) costs only itself.
    const size_t start = stream.rfind('$', pos);
    std::string cut = stream;
    cut.erase(start + 8, pos + 2 - (start + 8));
    EXPECT_EQ(decodeWhole(cut).frames.size(), total - 1) << "cut at " << start;
    pos += 2;
  }
}

TEST(FrameDecoder, SplitsGiveIdenticalFrames) {
  std::string stream;
  std::mt19937 rng(42);
  for (int i = 0; i < 200; ++i) {
    stream += kSession;
    if (i % 7 == 0) stream += "garbage\x02$PCDts:5,";  // a cut frame and noise
    if (i % 11 == 0) stream += withChecksum("PCLchecked " + std::to_string(i), i % 2) + "$";
  }
  const Decoded whole = decodeWhole(stream);
  ASSERT_GT(whole.frames.size(), 1000u);

  auto same = [&](const std::vector<Frame>& frames, const DecoderCounters& c) {
    ASSERT_EQ(frames.size(), whole.frames.size());
    for (size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i].code, whole.frames[i].code);
      EXPECT_EQ(frames[i].payload_view(), whole.frames[i].payload_view()) << i;
      EXPECT_EQ(frames[i].had_checksum, whole.frames[i].had_checksum);
    }
    EXPECT_EQ(c.frames_dropped, whole.counters.frames_dropped);
    EXPECT_EQ(c.truncated, whole.counters.truncated);
    EXPECT_EQ(c.bytes_skipped, whole.counters.bytes_skipped);
  };

  {  // byte by byte
    FrameDecoder d;
    std::vector<Frame> out;
    for (char c : stream) d.feed(&c, 1, out);
    d.finish(out);
    same(out, d.counters());
  }
  for (int trial = 0; trial < 20; ++trial) {  // random splits
    FrameDecoder d;
    std::vector<Frame> out;
    size_t pos = 0;
    std::uniform_int_distribution<size_t> len(0, 300);
    while (pos < stream.size()) {
      const size_t n = std::min(len(rng), stream.size() - pos);
      d.feed(stream.data() + pos, n, out);
      pos += n;
    }
    d.finish(out);
    same(out, d.counters());
  }
}

TEST(FrameDecoder, RandomBytesNeitherCrashNorGrow) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string noise(1 << 20, '\0');
  // Biased towards the protocol's special bytes so that the state machine is exercised.
  const char special[] = "$*\r\nPCDGEL0123456789ABCDEFabcdef:,";
  for (auto& c : noise) {
    const int b = byte(rng);
    c = b < 96 ? special[b % (sizeof(special) - 1)] : static_cast<char>(byte(rng));
  }
  FrameDecoder d;
  std::vector<Frame> out;
  const size_t capacity = d.bufferCapacity();
  for (size_t pos = 0; pos < noise.size(); pos += 4096) {
    d.feed(noise.data() + pos, std::min<size_t>(4096, noise.size() - pos), out);
    for (const auto& f : out) {
      ASSERT_LE(f.payload_len, imu_board::kMaxPayloadLen);
      ASSERT_EQ(f.payload[f.payload_len], '\0');
      for (size_t i = 0; i < f.payload_len; ++i) {
        ASSERT_GE(static_cast<unsigned char>(f.payload[i]), 0x20);
        ASSERT_LE(static_cast<unsigned char>(f.payload[i]), 0x7E);
      }
      imu_board::DataFields fields;
      d.parseData(f, fields);
    }
    out.clear();
  }
  d.finish(out);
  EXPECT_EQ(d.bufferCapacity(), capacity);  // fixed array: bounded whatever the input
  EXPECT_LE(d.unknownFieldNames().size(), FrameDecoder::kMaxUnknownNames);
  EXPECT_LE(d.counters().unknown_fields, FrameDecoder::kMaxUnknownHashes);
  EXPECT_GT(d.counters().frames_dropped + d.counters().bytes_skipped, 1000u);
  // After the storm the decoder still works.
  const std::string good = "\r\n$PCLalive*\r\n";
  d.feed(good.data(), good.size(), out);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.back().payload_view(), "alive");
}

TEST(FrameDecoder, SamplesLostAndUnknownFields) {
  FrameDecoder d;
  std::vector<Frame> out;
  const std::string s =
      "$PCDn:65533,foo:1,*\r\n$PCDn:65534,foo:2,bar:3,*\r\n$PCDn:1,*\r\n"  // 65535 and 0 lost
      "$PCDn:1,*\r\n"                                                     // repeat: no loss
      "$PCDn:5,ax:zz,*\r\n"                                               // 3 lost, bad value
      "$PCDx:1,*\r\n";                                                    // no n: no change
  d.feed(s.data(), s.size(), out);
  imu_board::DataFields f;
  for (const auto& fr : out) d.parseData(fr, f);
  EXPECT_EQ(d.counters().samples_lost, 5u);
  EXPECT_EQ(d.counters().unknown_fields, 2u);
  EXPECT_EQ(d.counters().bad_values, 1u);
  ASSERT_EQ(d.unknownFieldNames().size(), 2u);
  EXPECT_EQ(d.unknownFieldNames()[0], "foo");
  const std::string json = d.countersJson();
  EXPECT_NE(json.find("\"samples_lost\":5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"unknown_fields\":2"), std::string::npos) << json;
  EXPECT_NE(json.find("\"drops\":{"), std::string::npos) << json;
}

TEST(FrameDecoder, UnknownFieldsCountedOncePerNameEvenBeyondTheNameList) {
  FrameDecoder d;
  std::vector<Frame> out;
  std::string s;
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 200; ++i) s += "$PCDu" + std::to_string(i) + ":1,ax:2,*\r\n";
  }
  d.feed(s.data(), s.size(), out);
  imu_board::DataFields f;
  for (const auto& fr : out) {
    d.parseData(fr, f);
    EXPECT_TRUE(f.has(imu_board::FieldId::ax));
  }
  EXPECT_EQ(d.counters().unknown_fields, 200u);
  EXPECT_EQ(d.unknownFieldNames().size(), FrameDecoder::kMaxUnknownNames);
}

TEST(FrameDecoder, ResetForgetsPartialFrameWithoutCounting) {
  FrameDecoder d;
  std::vector<Frame> out;
  const std::string a = "$PCDts:1,ax:";
  const std::string b = "5,*\r\n$PCLok*\r\n";
  d.feed(a.data(), a.size(), out);
  d.reset();
  d.feed(b.data(), b.size(), out);
  EXPECT_EQ(payloads(out), (std::vector<std::string>{"Lok"}));
  EXPECT_EQ(d.counters().frames_dropped, 0u);
  EXPECT_EQ(d.counters().bytes_skipped, 3u);  // "5,*" outside any frame after the reset
}

TEST(FrameDecoder, LostLineEndInMixedStreamCostsAtMostOneFrame) {
  // The example session plus frames with checksums: drop any one CR, LF or CR LF, or
  // cut any one frame anywhere after its '$' (losing its tail and line end).
  std::string stream = kSession;
  stream += withChecksum("PCDts:1007750,n:4,ax:-3,*") + "\r\n";
  stream += withChecksum("PCG$GPGSA,A,3,18,21,24,15,,,,,,,,,18.95,17.30,7.74*0E", true) + "\r\n";
  stream += "$PCDts:1010250,n:5,*\r\n";
  const size_t total = decodeWhole(stream).frames.size();
  ASSERT_EQ(total, 9u);
  for (size_t pos = 0; pos < stream.size(); ++pos) {
    if (stream[pos] != '\r' && stream[pos] != '\n') continue;
    for (size_t len : {size_t{1}, size_t{2}}) {
      if (len == 2 && (stream[pos] != '\r' || stream[pos + 1] != '\n')) continue;
      std::string lost = stream;
      lost.erase(pos, len);
      EXPECT_GE(decodeWhole(lost).frames.size(), total - 1) << "lost " << len << " at " << pos;
    }
  }
  for (size_t start = stream.find('$'); start != std::string::npos;
       start = stream.find("\r\n$", start) == std::string::npos ? std::string::npos
                                                                : stream.find("\r\n$", start) + 2) {
    const size_t line_end = stream.find("\r\n", start);
    for (size_t cut = start + 1; cut < line_end; ++cut) {
      std::string damaged = stream;
      damaged.erase(cut, line_end + 2 - cut);
      EXPECT_GE(decodeWhole(damaged).frames.size(), total - 1) << "cut at " << cut;
    }
  }
}
