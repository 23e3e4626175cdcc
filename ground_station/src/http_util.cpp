#include "ground_station/http_util.h"

#include <sys/stat.h>

#include <cctype>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <random>

namespace ground_station {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::string_view stripSlash(std::string_view s) {
  while (!s.empty() && s.back() == '/') s.remove_suffix(1);
  return s;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool realPath(const std::string& p, std::string* out) {
  char buf[PATH_MAX];
  if (!::realpath(p.c_str(), buf)) return false;
  *out = buf;
  return true;
}

}  // namespace

std::vector<std::string> allowedOrigins(std::string_view configured, std::string_view bind_address, int port) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : configured) {
    if (c == ',' || c == ' ' || c == '\t' || c == '\n') {
      if (!cur.empty()) out.push_back(lower(stripSlash(cur)));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(lower(stripSlash(cur)));
  if (!out.empty()) return out;
  const std::string p = ":" + std::to_string(port);
  std::string bind(bind_address);
  if (bind.find(':') != std::string::npos && bind.front() != '[') bind = "[" + bind + "]";  // IPv6 literal
  out.push_back(lower("http://" + bind + p));
  out.push_back("http://localhost" + p);
  out.push_back("http://127.0.0.1" + p);
  out.push_back("http://[::1]" + p);
  return out;
}

bool originAllowed(std::string_view origin, const std::vector<std::string>& allowed) {
  if (origin.empty()) return true;
  const std::string o = lower(stripSlash(origin));
  for (const std::string& a : allowed)
    if (a == "*" || a == o) return true;
  return false;
}

bool hostAllowed(std::string_view host, const std::vector<std::string>& allowed) {
  if (host.empty()) return true;
  const std::string h = lower(stripSlash(host));
  for (const std::string& a : allowed) {
    if (a == "*") return true;
    const std::size_t p = a.find("://");
    if (p != std::string::npos && a.compare(p + 3, std::string::npos, h) == 0) return true;
  }
  return false;
}

bool percentDecode(std::string_view in, std::string* out) {
  out->clear();
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '%') {
      if (i + 2 >= in.size()) return false;
      const int h = hexValue(in[i + 1]), l = hexValue(in[i + 2]);
      if (h < 0 || l < 0) return false;
      out->push_back(static_cast<char>(h * 16 + l));
      i += 2;
    } else {
      out->push_back(in[i]);
    }
  }
  return true;
}

bool resolveStaticPath(const std::string& root, std::string_view target, std::string* path, std::string* why) {
  const std::size_t q = target.find_first_of("?#");
  if (q != std::string_view::npos) target = target.substr(0, q);
  if (target.empty() || target.front() != '/') { *why = "target must start with '/'"; return false; }
  if (target.size() > 1024) { *why = "path too long"; return false; }
  std::string rel;
  if (!percentDecode(target, &rel)) { *why = "bad percent escape"; return false; }
  if (rel.find('\0') != std::string::npos || rel.find('\\') != std::string::npos) {
    *why = "bad character in path";
    return false;
  }
  // every segment must be a plain name: no "..", no ".", no empty segment in the middle
  std::size_t start = 1;
  while (start <= rel.size()) {
    std::size_t end = rel.find('/', start);
    if (end == std::string::npos) end = rel.size();
    const std::string_view seg(rel.data() + start, end - start);
    if (seg == ".." || seg == ".") { *why = "dot segment in path"; return false; }
    if (seg.empty() && end != rel.size()) { *why = "empty segment in path"; return false; }
    start = end + 1;
  }
  if (rel == "/" || rel.back() == '/') rel += "index.html";
  std::string real_root, real_file;
  if (!realPath(root, &real_root)) { *why = "www_root does not exist"; return false; }
  if (!realPath(root + rel, &real_file)) { *why = "not found"; return false; }
  // symlinks are followed: the target itself must still be under the root
  if (real_file.size() <= real_root.size() || real_file.compare(0, real_root.size(), real_root) != 0 ||
      real_file[real_root.size()] != '/') {
    *why = "outside www_root";
    return false;
  }
  struct stat st;
  if (::stat(real_file.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) { *why = "not a regular file"; return false; }
  *path = real_file;
  return true;
}

bool isLoopbackAddress(std::string_view bind) {
  if (bind == "localhost" || bind == "::1" || bind == "[::1]") return true;
  return bind.size() > 4 && bind.compare(0, 4, "127.") == 0 && bind.find_first_not_of("0123456789.") == std::string_view::npos;
}

std::string makeToken() {
  std::random_device rd;  // /dev/urandom on Linux
  static const char kHex[] = "0123456789abcdef";
  std::string t;
  for (int i = 0; i < 4; ++i) {
    const uint32_t r = rd();
    for (int k = 0; k < 8; ++k) t.push_back(kHex[(r >> (4 * k)) & 0xF]);
  }
  return t;
}

bool tokenEqual(std::string_view a, std::string_view b) {
  // every byte of the expected token is compared, whatever came first
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    diff |= x ^ static_cast<unsigned char>(b[i]);
  }
  return diff == 0 && !b.empty();
}

namespace {

// Value of name=... in a list separated by sep ("a=1&token=x", "x=1; gs_token=y").
std::string_view listValue(std::string_view list, std::string_view name, char sep) {
  while (!list.empty()) {
    const std::size_t end = list.find(sep);
    std::string_view item = list.substr(0, end);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    if (item.size() > name.size() && item.compare(0, name.size(), name) == 0 && item[name.size()] == '=')
      return item.substr(name.size() + 1);
    if (end == std::string_view::npos) break;
    list.remove_prefix(end + 1);
  }
  return {};
}

}  // namespace

std::string requestToken(std::string_view target, std::string_view authorization, std::string_view cookie) {
  const std::size_t q = target.find('?');
  if (q != std::string_view::npos) {
    std::string_view query = target.substr(q + 1);
    query = query.substr(0, query.find('#'));
    std::string decoded;
    const std::string_view v = listValue(query, "token", '&');
    if (!v.empty() && percentDecode(v, &decoded)) return decoded;
  }
  static constexpr std::string_view kBearer = "Bearer ";
  if (authorization.size() > kBearer.size() && authorization.compare(0, kBearer.size(), kBearer) == 0)
    return std::string(authorization.substr(kBearer.size()));
  return std::string(listValue(cookie, kTokenCookie, ';'));
}

std::string_view mimeType(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  const std::size_t slash = path.rfind('/');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash))
    return "application/octet-stream";
  const std::string ext = lower(path.substr(dot + 1));
  if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json" || ext == "map") return "application/json; charset=utf-8";
  if (ext == "txt") return "text/plain; charset=utf-8";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "png") return "image/png";
  if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
  if (ext == "gif") return "image/gif";
  if (ext == "ico") return "image/x-icon";
  if (ext == "wasm") return "application/wasm";
  if (ext == "woff") return "font/woff";
  if (ext == "woff2") return "font/woff2";
  if (ext == "ttf") return "font/ttf";
  if (ext == "glb") return "model/gltf-binary";
  if (ext == "gltf") return "model/gltf+json";
  return "application/octet-stream";
}

}  // namespace ground_station
