#include "lab/limits.hpp"

#include "lab/job.hpp"

#include <cctype>
#include <string>

namespace hrcsim::lab {

void check_count(const CountLimit& limit, long long value) {
  check_option_range(std::string(limit.option), value, limit.lo, limit.hi);
}

bool is_choice(const ChoiceLimit& limit, std::string_view value) {
  for (const auto choice : limit.choices)
    if (choice == value)
      return true;
  return false;
}

std::string choice_list(const ChoiceLimit& limit) {
  std::string text;
  for (std::size_t i = 0; i < limit.choices.size(); ++i) {
    if (i > 0)
      text += i + 1 == limit.choices.size() ? " or " : ", ";
    const auto choice = limit.choices[i];
    const bool word = std::isalpha(static_cast<unsigned char>(choice.front())) != 0;
    if (!word)
      text += '\'';
    text += choice;
    if (!word)
      text += '\'';
  }
  return text;
}

std::string choice_error(const ChoiceLimit& limit, std::string_view value) {
  return "expected " + choice_list(limit) + ", got '" + std::string(value) + "'";
}

void check_choice(const ChoiceLimit& limit, std::string_view value) {
  if (!is_choice(limit, value))
    throw OptionError("--" + std::string(limit.option) + ": " + choice_error(limit, value));
}

} // namespace hrcsim::lab
