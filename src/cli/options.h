// Parsing the command line's comma-separated option values.
#pragma once

#include <string>
#include <vector>

namespace sonar_nn::cli {

/// "a,b,c" -> {"a", "b", "c"} (empty items dropped).
std::vector<std::string> splitList(const std::string& text);

/// "0.1,2,3e-2" -> numbers; InputError "option: 'x' is not a number" otherwise.
std::vector<double> parseNumberList(const std::string& text, const std::string& option);

/// parseNumberList of exactly `count` numbers; InputError naming the option otherwise.
std::vector<double> parseNumbers(const std::string& text, size_t count, const std::string& option);

/// As parseNumberList, and every value must be a whole number.
std::vector<long long> parseWholeNumberList(const std::string& text, const std::string& option);

/// What a user who just wrote `written` should know about where the tools look: a note
/// that the tools still read the shipped `shipped_name` (and how to use the new file), or
/// that the shipped file itself was replaced. `what` names the user ("the mlp model").
std::string readerNotice(const std::string& written, const std::string& shipped_name, const std::string& what);

}  // namespace sonar_nn::cli
