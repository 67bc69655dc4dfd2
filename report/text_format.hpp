#pragma once
// Number and text formatting for the HTML report: locale-free and deterministic (snprintf with the C
// locale's formats only), HTML-escaped where text comes from a file.

#include <cstdint>
#include <string>

namespace declash::report {

std::string with_commas(std::int64_t value);             // 22097 -> "22,097"
std::string fixed(double value, int digits);             // "%.*f"
std::string general(double value, int digits = 4);       // "%.*g"
std::string percent_text(std::int64_t part, std::int64_t whole);  // "11.05 %" (0 % of nothing)
std::string length_text(double meters);                  // "3.22 cm", "0.412 mm", "0"
std::string html_escape(const std::string& text);        // & < > " '

}  // namespace declash::report
