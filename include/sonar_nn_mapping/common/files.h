// Small file helpers: whole-file reads and atomic writes (temp file, then rename).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace sonar_nn {

/// Reads a whole file. Throws InputError naming the file when it cannot be read.
std::string readTextFile(const std::string& path);

/// Writes `path` atomically: `write` fills a temporary file in the same directory (its name
/// is passed in), which then replaces `path` by a rename, so a reader, or a process killed
/// mid-write, never leaves a half-written `path`. The temporary file is removed on failure.
/// Throws std::runtime_error naming `path`.
void replaceFileAtomically(const std::string& path, const std::function<void(const std::string& temporary)>& write);

/// Writes `content` to `path` through a temporary file in the same directory and a rename,
/// so a reader never sees a half-written file. Throws std::runtime_error on failure.
void writeFileAtomically(const std::string& path, const std::string& content);

/// Creates a directory and its parents if missing. Throws std::runtime_error on failure.
void makeDirectories(const std::string& path);

/// Checks, before any long work and without creating anything, that `dir` can be written
/// later: it is a writable directory, or it is missing and its nearest existing ancestor is
/// a writable directory. Throws InputError "option: dir: reason".
void checkOutputDirectory(const std::string& dir, const std::string& option);

/// checkOutputDirectory for the directory a file will be written to; also refuses a path
/// that is an existing directory.
void checkOutputFile(const std::string& path, const std::string& option);

/// The finite number that `text` is, entirely ("2", "-0.5", "1e-3"); nothing for anything
/// else (empty, trailing characters, NaN, Inf).
std::optional<double> parseFiniteNumber(const std::string& text);

/// The whitespace-separated numbers of one line of a text file ('#' starts a comment; an
/// empty result for a blank line). Throws InputError "where: 'x' is not a number".
std::vector<double> parseNumberLine(std::string line, const std::string& where);

/// The directory part of a path ("a/b/c.yaml" -> "a/b"; "c.yaml" -> ".").
std::string parentDirectory(const std::string& path);

}  // namespace sonar_nn
