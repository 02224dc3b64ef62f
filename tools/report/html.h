// HTML building blocks of `t3dv report`: escaping, base64 data URIs for embedded images, the
// stable colours of classes and labels, number formatting, and the page skeleton (one
// self-contained document: inline CSS, no scripts, no external references).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "t3dv/io.h"
#include "t3dv/status.h"

namespace t3dv::report {

/// Escapes &, <, >, " and ' for text and attribute values.
std::string html_escape(const std::string& s);

/// RFC 4648 base64 (with padding).
std::string base64(std::span<const std::uint8_t> bytes);

/// `data:image/png;base64,...` of `image` encoded as PNG through OpenImageIO.
/// Errors: those of encode_image.
Result<std::string> png_data_uri(const Image& image);

/// A colour that depends only on the class id (a hash of it mapped to a hue with a few
/// lightness steps), "#rrggbb". Stable across runs and files, distinct for nearby ids.
std::string class_color(std::uint32_t class_id);
/// The same for a label string (FNV-1a of its bytes); the empty label is light grey.
std::string label_color(const std::string& label);

/// "#000000" or "#ffffff", whichever reads better on the background colour `hex` ("#rrggbb").
std::string text_color_on(const std::string& hex);

/// "1.23 MB", "456 kB", "789 B" (decimal units).
std::string human_bytes(double bytes);
/// printf-style "%.*f".
std::string fixed(double v, int decimals);

/// One section of the page.
struct Section {
  std::string id;     ///< anchor
  std::string title;  ///< heading text (escaped by render)
  std::string body;   ///< HTML
};

/// The whole document: `title` (escaped), a summary block (HTML), a table of contents and the
/// sections in order.
std::string render_page(const std::string& title, const std::string& summary_html,
                        const std::vector<Section>& sections);

}  // namespace t3dv::report
