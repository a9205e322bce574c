// Validators of number options whose messages say what is wanted (CLI11's
// PositiveNumber and NonNegativeNumber print DBL_MAX in theirs); CLI11 puts
// the option's name before the message.
#ifndef PROBECAL_APPS_PROBECAL_NUMBER_OPTIONS_H_
#define PROBECAL_APPS_PROBECAL_NUMBER_OPTIONS_H_

#include <CLI/CLI.hpp>
#include <string>

namespace probecal::cli {

inline CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value) || !(value > 0.0)) {
          return "expected a number > 0, got " + text;
        }
        return {};
      },
      "> 0");
}

inline CLI::Validator NonNegative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value) || !(value >= 0.0)) {
          return "expected a number >= 0, got " + text;
        }
        return {};
      },
      ">= 0");
}

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_NUMBER_OPTIONS_H_
