// libFuzzer target: what a browser (or anyone on the network) sends the ground station:
// the WebSocket client message (parseClientMessage), the request target (percentDecode,
// resolveStaticPath against a fixed www_root with a symlink out of it), the Host and
// Origin headers (hostAllowed, originAllowed) and the access token (requestToken,
// tokenEqual). The input is split at the first two NUL bytes into a message/target, a
// header value and a configured origin list. Checks, besides the sanitizers:
// - a parsed client message is one of the protocol's: rate clamped to [1, 50], a frame
//   of at most 64 bytes;
// - percentDecode: the output has one byte per escape and plain byte; a refusal means
//   a '%' not followed by two hex digits; decoding a full re-encoding gives it back;
// - a resolved static path is a regular file of the fixture under the real root;
// - Host/Origin checks ignore case, accept only what names an allowed origin and
//   always accept with "*";
// - the token found in a query equals the decoded value given; tokenEqual is equality.
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "ground_station/http_util.h"
#include "ground_station/state.h"

using namespace ground_station;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

// www_root with index.html, app.js, sub/page.css, an empty folder, a symlink to a file
// outside and one to the folder above; made once per process.
struct Fixture {
  std::string top, root, real_root;
  std::vector<std::string> files;  // real paths of the regular files under the root
  Fixture() {
    char tmpl[] = "/tmp/fuzz_gs_www_XXXXXX";
    require(mkdtemp(tmpl) != nullptr);
    top = tmpl;
    root = top + "/www";
    require(mkdir(root.c_str(), 0755) == 0 && mkdir((root + "/sub").c_str(), 0755) == 0 &&
            mkdir((root + "/empty").c_str(), 0755) == 0);
    for (const char* f : {"/index.html", "/app.js", "/sub/page.css", "/sub/index.html"}) std::ofstream(root + f) << "x";
    std::ofstream(top + "/secret.txt") << "secret";
    require(symlink((top + "/secret.txt").c_str(), (root + "/leak.txt").c_str()) == 0);
    require(symlink(top.c_str(), (root + "/up").c_str()) == 0);
    char buf[PATH_MAX];
    require(realpath(root.c_str(), buf) != nullptr);
    real_root = buf;
    for (const char* f : {"/index.html", "/app.js", "/sub/page.css", "/sub/index.html"}) files.push_back(real_root + f);
  }
  ~Fixture() {
    std::error_code ec;
    std::filesystem::remove_all(top, ec);
  }
};

void checkClientMessage(std::string_view text) {
  ClientMessage m;
  std::string error;
  if (!parseClientMessage(text, &m, &error)) {
    require(!error.empty());
    return;
  }
  require(text.size() <= kMaxClientMessageBytes);
  switch (m.type) {
    case ClientMessage::Type::kRate: require(m.rate_hz >= kMinRateHz && m.rate_hz <= kMaxRateHz); break;
    case ClientMessage::Type::kCommand: require(m.frame.size() <= 64); break;
    case ClientMessage::Type::kRecord: break;
  }
}

bool isHex(char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; }

void checkPercentDecode(std::string_view in) {
  std::string out;
  const bool ok = percentDecode(in, &out);
  bool well_formed = true;
  std::size_t escapes = 0;
  for (std::size_t i = 0; i < in.size() && well_formed; ++i) {
    if (in[i] != '%') continue;
    well_formed = i + 2 < in.size() && isHex(in[i + 1]) && isHex(in[i + 2]);
    ++escapes;
    i += 2;
  }
  require(ok == well_formed);
  if (!ok) return;
  require(out.size() == in.size() - 2 * escapes);
  // every byte escaped decodes back to the same bytes
  static const char kHex[] = "0123456789ABCDEF";
  std::string encoded;
  for (unsigned char c : out) {
    encoded.push_back('%');
    encoded.push_back(kHex[c >> 4]);
    encoded.push_back(kHex[c & 15]);
  }
  std::string again;
  require(percentDecode(encoded, &again) && again == out);
}

void checkStaticPath(const Fixture& fx, std::string_view target) {
  std::string path, why;
  if (!resolveStaticPath(fx.root, target, &path, &why)) {
    require(!why.empty());
    return;
  }
  bool known = false;
  for (const std::string& f : fx.files) known = known || f == path;
  require(known);  // only the fixture's regular files under the root, never leak.txt
  struct stat st;
  require(stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode));
}

void checkHostAndOrigin(std::string_view value, std::string_view configured) {
  const std::vector<std::string> allowed = allowedOrigins(configured, "127.0.0.1", 8080);
  require(!allowed.empty());
  bool any = false;
  for (const std::string& a : allowed) any = any || a == "*";
  const bool host_ok = hostAllowed(value, allowed);
  const bool origin_ok = originAllowed(value, allowed);
  // case does not matter
  std::string upper(value);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  require(hostAllowed(upper, allowed) == host_ok && originAllowed(upper, allowed) == origin_ok);
  if (any || value.empty()) {
    require(host_ok && origin_ok);
    return;
  }
  std::string v = lower(value);
  while (!v.empty() && v.back() == '/') v.pop_back();
  if (host_ok) {  // the host:port of one allowed origin, exactly
    bool named = false;
    for (const std::string& a : allowed) {
      const std::size_t p = a.find("://");
      named = named || (p != std::string::npos && a.substr(p + 3) == v);
    }
    require(named);
  }
  if (origin_ok) {
    bool listed = false;
    for (const std::string& a : allowed) listed = listed || a == v;
    require(listed);
  }
}

void checkToken(std::string_view target, std::string_view header) {
  const std::string from_query = requestToken(target, "", "");
  const std::string from_any = requestToken(target, header, header);
  if (target.find('?') == std::string_view::npos) require(from_query.empty());
  if (!from_query.empty()) require(from_any == from_query);  // the query wins
  require(tokenEqual(from_any, from_any) == !from_any.empty());
  require(tokenEqual(header, target) == (header == target && !target.empty()));
  const std::string t = makeToken();
  require(t.size() == 32 && tokenEqual(t, t) && tokenEqual(target, t) == (target == t));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Fixture fx;
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t a = all.find('\0');
  const std::string_view first = all.substr(0, a);
  const std::string_view rest = a == std::string_view::npos ? std::string_view() : all.substr(a + 1);
  const std::size_t b = rest.find('\0');
  const std::string_view second = rest.substr(0, b);
  const std::string_view third = b == std::string_view::npos ? std::string_view() : rest.substr(b + 1);

  checkClientMessage(all);
  checkClientMessage(first);
  checkPercentDecode(all);
  checkStaticPath(fx, first);
  checkStaticPath(fx, std::string("/") + std::string(first));
  checkHostAndOrigin(second, third);
  checkHostAndOrigin(first, "");
  checkToken(first, second);
  return 0;
}
