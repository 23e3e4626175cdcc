// HTTP helpers of the ground station's server (ROS-free): which WebSocket origins are
// allowed, which file a request path names under www_root (never outside it), content
// types.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace ground_station {

// The allowed Origin values. Empty `configured` (comma/space separated list) means the
// page's own origins: http://<bind>:<port>, http://localhost:<port>,
// http://127.0.0.1:<port> (and http://[::1]:<port>). "*" allows any origin (only for
// deliberate use behind something else that checks).
std::vector<std::string> allowedOrigins(std::string_view configured, std::string_view bind_address, int port);

// An Origin header is allowed when it equals one of the list (case-insensitive, a
// trailing '/' ignored). A missing Origin (empty: not a browser, which always sends one
// on a WebSocket handshake) is allowed: the check is there against other web sites
// driving the user's browser, not against local programs.
bool originAllowed(std::string_view origin, const std::vector<std::string>& allowed);

// The Host header of a request must name one of the allowed origins' host:port (so a
// foreign site cannot reach the server through DNS rebinding: its pages would send its
// own name as Host). Missing Host (not a browser) is allowed; "*" allows any.
bool hostAllowed(std::string_view host, const std::vector<std::string>& allowed_origins);

// Resolves a request target ("/app.js?x=1") to a regular file under root. "/" maps to
// index.html. Refused (false, reason in *why): percent-decoding errors, NUL, backslash,
// any ".." or "." segment, a resolved path (symlinks followed) outside root's real path,
// anything but a regular file.
bool resolveStaticPath(const std::string& root, std::string_view target, std::string* path, std::string* why);

// Content-Type by extension (text types with charset=utf-8); application/octet-stream
// when unknown.
std::string_view mimeType(std::string_view path);

// Percent-decoding; false on a bad escape.
bool percentDecode(std::string_view in, std::string* out);

// ---- access token (README "Safety": required when bound beyond loopback)

// True for an address that only this machine reaches: 127.0.0.0/8, ::1, "localhost".
bool isLoopbackAddress(std::string_view bind_address);
// A fresh random token: 32 hex digits (128 bits from the system's random source).
std::string makeToken();
// Equal strings, in a time that does not depend on where they differ.
bool tokenEqual(std::string_view a, std::string_view b);
// The token a request carries, empty when none: the query's token=... of the target,
// else "Authorization: Bearer ...", else the cookie kTokenCookie (set by the server on
// the first page load with ?token=, so that the page's own requests carry it).
constexpr const char* kTokenCookie = "gs_token";
std::string requestToken(std::string_view target, std::string_view authorization, std::string_view cookie);

}  // namespace ground_station
