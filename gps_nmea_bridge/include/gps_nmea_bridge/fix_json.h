// One epoch as a JSON line (nmea_dump's output format; keys in README.md).
#pragma once

#include <string>

#include "gps_nmea_bridge/epoch_assembler.h"

namespace gps_nmea {

// "2010-02-05T08:50:33.000Z" when both date and time are known, else empty.
std::string iso8601_utc(const Fix& fix);
// "08:50:33.000" when the time of day is known, else empty.
std::string time_of_day_text(const Fix& fix);

std::string fix_to_json(const Fix& fix);

}  // namespace gps_nmea
