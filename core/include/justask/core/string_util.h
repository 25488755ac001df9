#pragma once
// Splitting the comma-separated lists of command-line options and configs, and joining lists
// for messages.

#include <string>
#include <vector>

namespace justask {

/// The items of `text` between the separators, as std::getline splits it: "a,,b," gives
/// a, "", b (an empty item between two separators, none after a final one); "" gives none.
/// With dropEmpty (the default) the empty items are left out: "a,,b," gives a, b.
std::vector<std::string> splitList(const std::string& text, char separator = ',', bool dropEmpty = true);

/// The items with `separator` between them ("a, b" for ", "); "" for none.
std::string joinList(const std::vector<std::string>& items, const std::string& separator = ", ");

}  // namespace justask
