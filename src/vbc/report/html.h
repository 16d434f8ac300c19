// Building blocks of a self-contained HTML page (report.h): escaping of text from files, base64
// data: URIs for embedded images, tables of flattened JSON.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vbc/util/json_io.h"

namespace vbc {

// Escapes & < > " ' so that `text` is shown literally in element content and attribute values.
std::string HtmlEscape(std::string_view text);

// Standard base64 (RFC 4648, with '=' padding) and its inverse. Base64Decode throws InputError on
// a character outside the alphabet.
std::string Base64Encode(std::string_view bytes);
std::string Base64Decode(std::string_view text);

// Image file formats for data: URIs.
enum class DataUriFormat { kPng, kJpeg };

// "data:image/png;base64,..." of the image encoded with cv::imencode (JPEG quality 1..100).
// VBC_CHECKs that encoding succeeds (an empty or unsupported Mat is a bug of the caller).
std::string ImageDataUri(const cv::Mat& image, DataUriFormat format, int jpeg_quality = 90);

// Nested objects flattened to (dotted key, value) pairs in key order: {"mls": {"alpha": 2}} ->
// ("mls.alpha", "2"). Strings without quotes; arrays as compact JSON. A scalar root gives ("", v).
std::vector<std::pair<std::string, std::string>> FlattenJson(const Json& json);

// A scalar JSON value as text: strings unquoted, numbers with up to 6 significant digits, null
// as "-"; arrays and objects as compact JSON.
std::string JsonValueText(const Json& value);

}  // namespace vbc
