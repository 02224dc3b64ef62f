// HTML helpers of the report (html.h).
#include "html.h"

#include <cmath>
#include <cstdio>

namespace t3dv::report {

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string base64(std::span<const std::uint8_t> bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8) |
                            std::uint32_t(bytes[i + 2]);
    o += kAlphabet[(v >> 18) & 63];
    o += kAlphabet[(v >> 12) & 63];
    o += kAlphabet[(v >> 6) & 63];
    o += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t v = std::uint32_t(bytes[i]) << 16;
    o += kAlphabet[(v >> 18) & 63];
    o += kAlphabet[(v >> 12) & 63];
    o += "==";
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t v = (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8);
    o += kAlphabet[(v >> 18) & 63];
    o += kAlphabet[(v >> 12) & 63];
    o += kAlphabet[(v >> 6) & 63];
    o += '=';
  }
  return o;
}

Result<std::string> png_data_uri(const Image& image) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> png, encode_image(image, "png"));
  return "data:image/png;base64," + base64(png);
}

namespace {

// splitmix64's finaliser: a well-mixed hash of small integers.
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::string hsl_hex(double h, double s, double l) {
  // HSL to RGB (h in [0,360)).
  const double c = (1 - std::fabs(2 * l - 1)) * s;
  const double hp = h / 60.0;
  const double x = c * (1 - std::fabs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) {
    r = c, g = x;
  } else if (hp < 2) {
    r = x, g = c;
  } else if (hp < 3) {
    g = c, b = x;
  } else if (hp < 4) {
    g = x, b = c;
  } else if (hp < 5) {
    r = x, b = c;
  } else {
    r = c, b = x;
  }
  const double m = l - c / 2;
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", int(std::lround((r + m) * 255)),
                int(std::lround((g + m) * 255)), int(std::lround((b + m) * 255)));
  return buf;
}

std::string color_of_hash(std::uint64_t h) {
  const double hue = double(h % 3600) / 10.0;
  const double sat = 0.55 + 0.1 * double((h >> 16) % 4);
  const double light = 0.38 + 0.08 * double((h >> 24) % 4);
  return hsl_hex(hue, sat, light);
}

}  // namespace

std::string class_color(std::uint32_t class_id) {
  return color_of_hash(mix64(class_id));
}

std::string label_color(const std::string& label) {
  if (label.empty()) return "#dddddd";
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : label) h = (h ^ c) * 0x100000001b3ull;
  return color_of_hash(mix64(h));
}

std::string text_color_on(const std::string& hex) {
  if (hex.size() != 7 || hex[0] != '#') return "#000000";
  auto channel = [&](int i) {
    return double(std::stoi(hex.substr(std::size_t(1 + 2 * i), 2), nullptr, 16)) / 255.0;
  };
  // Rec. 709 luma of the sRGB values: good enough to pick black or white text.
  const double y = 0.2126 * channel(0) + 0.7152 * channel(1) + 0.0722 * channel(2);
  return y > 0.5 ? "#000000" : "#ffffff";
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string human_bytes(double bytes) {
  if (bytes >= 1e9) return fixed(bytes / 1e9, 2) + " GB";
  if (bytes >= 1e6) return fixed(bytes / 1e6, 2) + " MB";
  if (bytes >= 1e3) return fixed(bytes / 1e3, 1) + " kB";
  return fixed(bytes, 0) + " B";
}

std::string render_page(const std::string& title, const std::string& summary_html,
                        const std::vector<Section>& sections) {
  std::string o;
  o += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  o += html_escape(title);
  o += "</title>\n<style>\n"
       "body{font-family:'DejaVu Sans',Arial,sans-serif;margin:24px;color:#222;"
       "background:#fafafa;max-width:1160px}\n"
       "h1{font-size:22px;margin:0 0 8px}h2{font-size:18px;border-bottom:1px solid #ccc;"
       "padding-bottom:4px;margin-top:28px}\n"
       "table{border-collapse:collapse;font-size:13px;margin:8px 0}"
       "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
       "th{background:#eee}td.l,th.l{text-align:left}\n"
       "figure{margin:8px 0}figcaption{font-size:12px;color:#555}\n"
       ".thumbs{display:flex;flex-wrap:wrap;gap:8px}"
       ".thumbs figure{margin:0;background:#fff;border:1px solid #ddd;padding:4px;"
       "text-align:center}\n"
       ".heat img{width:480px;height:480px;image-rendering:pixelated;border:1px solid #999}\n"
       ".graph svg{max-width:100%;height:auto}\n"
       ".note{font-size:12px;color:#666}\n"
       "nav a{margin-right:12px;font-size:13px}\n"
       "</style>\n</head>\n<body>\n<h1>";
  o += html_escape(title);
  o += "</h1>\n";
  o += summary_html;
  o += "<nav>";
  for (const Section& s : sections) {
    o += "<a href=\"#" + html_escape(s.id) + "\">" + html_escape(s.title) + "</a>";
  }
  o += "</nav>\n";
  for (const Section& s : sections) {
    o += "<section id=\"" + html_escape(s.id) + "\">\n<h2>" + html_escape(s.title) + "</h2>\n";
    o += s.body;
    o += "\n</section>\n";
  }
  o += "</body>\n</html>\n";
  return o;
}

}  // namespace t3dv::report
