#include "gps_nmea_bridge/sentence_parser.h"

namespace gps_nmea {
namespace {

// The sentence formatter (the three letters after the talker) to a type.
bool lookup_type(std::string_view f, SentenceType* type) {
  if (f.size() != 3) return false;
  // Switch on the first letter, then compare: cheaper than a map, no allocation.
  switch (f[0]) {
    case 'G':
      if (f == "GGA") { *type = SentenceType::kGGA; return true; }
      if (f == "GSA") { *type = SentenceType::kGSA; return true; }
      if (f == "GSV") { *type = SentenceType::kGSV; return true; }
      if (f == "GLL") { *type = SentenceType::kGLL; return true; }
      if (f == "GST") { *type = SentenceType::kGST; return true; }
      if (f == "GNS") { *type = SentenceType::kGNS; return true; }
      return false;
    case 'R': if (f == "RMC") { *type = SentenceType::kRMC; return true; } return false;
    case 'V': if (f == "VTG") { *type = SentenceType::kVTG; return true; } return false;
    case 'Z': if (f == "ZDA") { *type = SentenceType::kZDA; return true; } return false;
    case 'H': if (f == "HDT") { *type = SentenceType::kHDT; return true; } return false;
    case 'T': if (f == "THS") { *type = SentenceType::kTHS; return true; } return false;
    default: return false;
  }
}

bool is_talker_char(char c) { return c >= 'A' && c <= 'Z'; }

}  // namespace

ParseOutcome SentenceParser::parse(std::string_view frame, Sentence* out) {
  ++counters_.frames;
  std::string_view payload;
  switch (check_frame(frame, &payload)) {
    case FrameStatus::kTooShort:
      ++counters_.too_short;
      return ParseOutcome::kTooShort;
    case FrameStatus::kBadChecksum:
      ++counters_.bad_checksum;
      return ParseOutcome::kBadChecksum;
    case FrameStatus::kNoChecksum:
      ++counters_.no_checksum;
      if (options_.require_checksum) return ParseOutcome::kChecksumMissing;
      break;
    case FrameStatus::kGoodChecksum:
      break;
  }
  split_fields(payload, &fields_);
  const std::string_view address = fields_[0];
  if (!address.empty() && address[0] == 'P') {
    ++counters_.proprietary;
    return ParseOutcome::kProprietary;
  }
  SentenceType type;
  if (address.size() != 5 || !is_talker_char(address[0]) || !is_talker_char(address[1]) ||
      !lookup_type(address.substr(2), &type)) {
    ++counters_.unknown;
    return ParseOutcome::kUnknown;
  }
  if (fields_.overflow) {
    ++counters_.malformed;
    return ParseOutcome::kMalformed;
  }
  out->type = type;
  out->talker[0] = address[0];
  out->talker[1] = address[1];
  bool ok = false;
  switch (type) {
    case SentenceType::kGGA: ok = decode_gga(fields_, &out->gga); break;
    case SentenceType::kRMC: ok = decode_rmc(fields_, &out->rmc); break;
    case SentenceType::kGSA: ok = decode_gsa(fields_, &out->gsa); break;
    case SentenceType::kGSV: ok = decode_gsv(fields_, &out->gsv); break;
    case SentenceType::kVTG: ok = decode_vtg(fields_, &out->vtg); break;
    case SentenceType::kGLL: ok = decode_gll(fields_, &out->gll); break;
    case SentenceType::kZDA: ok = decode_zda(fields_, &out->zda); break;
    case SentenceType::kGST: ok = decode_gst(fields_, &out->gst); break;
    case SentenceType::kGNS: ok = decode_gns(fields_, &out->gns); break;
    case SentenceType::kHDT: ok = decode_hdt(fields_, &out->heading); break;
    case SentenceType::kTHS: ok = decode_ths(fields_, &out->heading); break;
    case SentenceType::kCount: break;
  }
  if (!ok) {
    ++counters_.malformed;
    return ParseOutcome::kMalformed;
  }
  ++counters_.decoded;
  if (type == SentenceType::kRMC && out->rmc.repaired) ++counters_.repaired;
  return ParseOutcome::kDecoded;
}

}  // namespace gps_nmea
