#include "vbc/report/html.h"

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>

#include "vbc/util/exception.h"

namespace vbc {

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {
constexpr char kBase64Alphabet[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}  // namespace

std::string Base64Encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  // Whole groups of three bytes -> four characters.
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) |
                       (static_cast<uint8_t>(bytes[i + 1]) << 8) | static_cast<uint8_t>(bytes[i + 2]);
    for (int shift = 18; shift >= 0; shift -= 6) out += kBase64Alphabet[(v >> shift) & 63];
  }
  // The last one or two bytes, padded.
  const size_t rest = bytes.size() - i;
  if (rest > 0) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    out += kBase64Alphabet[(v >> 18) & 63];
    out += kBase64Alphabet[(v >> 12) & 63];
    out += rest == 2 ? kBase64Alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string Base64Decode(std::string_view text) {
  std::string out;
  out.reserve(text.size() / 4 * 3);
  uint32_t v = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    const char* p = std::char_traits<char>::find(kBase64Alphabet, 64, c);
    if (!p) VBC_THROW_INPUT("base64: unexpected character '{}'", c);
    v = (v << 6) | static_cast<uint32_t>(p - kBase64Alphabet);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((v >> bits) & 0xff);
    }
  }
  return out;
}

std::string ImageDataUri(const cv::Mat& image, DataUriFormat format, int jpeg_quality) {
  VBC_CHECK(!image.empty());
  std::vector<uchar> bytes;
  const bool jpeg = format == DataUriFormat::kJpeg;
  std::vector<int> params;
  if (jpeg) params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  VBC_CHECK(cv::imencode(jpeg ? ".jpg" : ".png", image, bytes, params));
  return std::string(jpeg ? "data:image/jpeg;base64," : "data:image/png;base64,") +
         Base64Encode(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

std::string JsonValueText(const Json& value) {
  if (value.is_null()) return "-";
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return fmt::format("{:.6g}", value.get<double>());
  return value.dump();
}

namespace {
void Flatten(const Json& json, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>* out) {
  if (json.is_object() && !json.empty()) {
    for (const auto& [key, value] : json.items())
      Flatten(value, prefix.empty() ? key : prefix + "." + key, out);
  } else {
    out->emplace_back(prefix, JsonValueText(json));
  }
}
}  // namespace

std::vector<std::pair<std::string, std::string>> FlattenJson(const Json& json) {
  std::vector<std::pair<std::string, std::string>> out;
  Flatten(json, "", &out);
  return out;
}

}  // namespace vbc
