// Nearest-match suggestions for misspelt keys, options and names ("did you mean ...?").
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hrcsim {

/// Levenshtein distance (insertions, deletions, substitutions each cost 1).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word`, if it is close enough to be a plausible typo: at most
/// max(2, |word| / 3) edits away. Ties go to the earlier candidate.
std::optional<std::string> nearest(std::string_view word, const std::vector<std::string>& candidates);

} // namespace hrcsim
