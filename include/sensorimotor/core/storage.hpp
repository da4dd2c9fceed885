#pragma once
/// \file
/// The cv::FileStorage gate of every module's save() and load().
///
/// OpenCV 4.6's readers (persistence_yml.cpp, persistence_xml.cpp, persistence_json.cpp) were
/// written for the files its own emitters write. On other bytes they can dereference NULL
/// (a NUL byte in an XML line), loop forever (a YAML root collection that does not start in
/// column 0, followed by a dedented line), throw std::length_error (a mutated YAML key) or read
/// past a buffer (the base64 paths). So load() first checks that the text is in the subset
/// that cv::FileStorage's emitters write, and only then lets OpenCV parse it:
///
/// - every format: no NUL or other control byte except tab, CR and LF; no "$base64$" payload;
///   nesting at most `max_storage_depth` deep.
/// - YAML: the header lines "%YAML:1.0" and "---" exactly; a root block map whose keys start
///   in column 0; no further document markers ("---", "..."), directives, comments, anchors,
///   aliases or multi-line literals; no tab in the indentation; tags only !!opencv-matrix and
///   !!opencv-nd-matrix; quoted strings closed on their line with the escapes \" \\ \n \r \t;
///   flow collections ([...], {...}) balanced and comma-separated.
/// - XML: the prolog <?xml version="1.0"?>, one <opencv_storage> root, elements named
///   [A-Za-z_][A-Za-z0-9_.-]* with at most a type_id="..." attribute, matching end tags, text
///   without '<' and with '&' only in &lt; &gt; &amp; &quot; &apos;; no comments, CDATA,
///   DOCTYPE or processing instructions after the prolog.
/// - JSON: one object (RFC 8259 grammar) of strings, numbers (and OpenCV's .Nan, .Inf, -.Inf),
///   arrays and objects; strings with the escapes \" \\ \/ \b \f \n \r \t; no true/false/null.
///
/// Compressed files (a path ending in .gz) are zlib's and go to OpenCV unchecked: the library
/// has no zlib of its own to inflate them with (the fuzz targets read plain text).

#include <opencv2/core/persistence.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace sensorimotor::detail::storage {

/// Deepest nesting of collections (or XML elements) load() accepts.
inline constexpr int max_storage_depth = 64;

/// Throws InvalidArgument naming `function` and argument `path` (quoting `path_text`) unless
/// `text` is in the subset above. The format is the one cv::FileStorage would detect from the
/// content: "<?xml" → XML, "%YAML" → YAML, "{" → JSON; anything else is refused.
void check_text(std::string_view text, const char* function, const std::string& path_text);

/// Opens `path` for reading: reads the file, checks it with check_text (unless it ends in .gz),
/// then opens it in OpenCV; every failure, including OpenCV's exceptions, is InvalidArgument.
void open_for_reading(cv::FileStorage& fs, const std::string& path, const char* function);

/// Opens `path` for writing (.yml/.yaml, .json or .xml, optionally + .gz); InvalidArgument
/// when the file cannot be written.
void open_for_writing(cv::FileStorage& fs, const std::string& path, const char* function);

/// What a node holds, for the "got" part of a loader's message: "none", "an integer",
/// "a real", "a string", "a sequence", "a map" or "another node".
std::string node_kind(const cv::FileNode& node);

/// Throws InvalidArgument naming `function` unless the file's root holds `format: <format>`
/// (a string) and `version: <version>` (an integer), as every module's save() writes them;
/// the message quotes the format or version found, or the kind of node (node_kind).
void check_header(const cv::FileStorage& fs, const char* format, int version, const char* function);

}  // namespace sensorimotor::detail::storage
