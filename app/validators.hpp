// Option validators shared by the subcommands, with messages that say what was expected.
#pragma once

#include "lab/limits.hpp"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace hrcsim::app {

/// A number strictly between 0 and 1 (a significance or confidence level).
inline CLI::Validator open_unit_interval() {
  return CLI::Validator(
      [](std::string& text) {
        try {
          std::size_t used = 0;
          const double x = std::stod(text, &used);
          if (used == text.size() && x > 0 && x < 1)
            return std::string();
        } catch (const std::exception&) {
        }
        return "expected a number strictly between 0 and 1, got " + text;
      },
      "in (0, 1)");
}

/// A whole number >= 0 (CLI11 would wrap "-3" into 2^64 - 3 for an unsigned option).
inline CLI::Validator non_negative_integer() {
  return CLI::Validator(
      [](std::string& text) {
        return !text.empty() && text[0] == '-' ? "expected a non-negative integer, got " + text
                                               : std::string();
      },
      ">= 0");
}

/// `text` as a whole number if all of it is one ("2.5", "2x" and "" are not).
inline std::optional<long> whole_number(const std::string& text) {
  try {
    std::size_t used = 0;
    const long x = std::stol(text, &used);
    if (used == text.size())
      return x;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

/// A whole number >= `least` ("2.5" and "1" are refused for a group count of at least 2).
inline CLI::Validator integer_at_least(long least) {
  return CLI::Validator(
      [least](std::string& text) {
        const auto x = whole_number(text);
        return x && *x >= least
                   ? std::string()
                   : "expected a whole number >= " + std::to_string(least) + ", got " + text;
      },
      ">= " + std::to_string(least));
}

/// A whole number in [lo, hi] ("--reps 2.5" gets this message, not CLI11's "not in range").
inline CLI::Validator integer_in(long lo, long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) {
        const auto x = whole_number(text);
        return x && *x >= lo && *x <= hi
                   ? std::string()
                   : "expected a whole number in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got " + text;
      },
      "in " + std::to_string(lo) + ".." + std::to_string(hi));
}

/// The same for a row of lab/limits.hpp, the one table the library's checks read too.
inline CLI::Validator integer_in(const lab::CountLimit& limit) {
  return integer_in(static_cast<long>(limit.lo), static_cast<long>(limit.hi));
}

/// One of a row's choices of lab/limits.hpp, with the library's message ("--method: expected sobol,
/// morris or shapley, got 'fast'") and CLI11's "{sobol,morris,shapley}" in the help.
inline CLI::Validator one_of(const lab::ChoiceLimit& limit) {
  std::string shown = "{";
  for (const auto choice : limit.choices)
    shown += (shown.size() > 1 ? "," : "") + std::string(choice);
  shown += "}";
  return CLI::Validator(
      [&limit](std::string& text) {
        return lab::is_choice(limit, text) ? std::string() : lab::choice_error(limit, text);
      },
      shown);
}

} // namespace hrcsim::app
