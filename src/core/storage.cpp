// The text gate in front of OpenCV 4.6's cv::FileStorage readers (see core/storage.hpp for the
// accepted subset and why it exists).
#include <sensorimotor/core/storage.hpp>

#include <sensorimotor/core/validate.hpp>

#include <algorithm>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sensorimotor::detail::storage {
namespace {

constexpr const char* kSubset = "must name a file in the subset cv::FileStorage writes";

// Reports the first offending byte with its line, e.g. "'m.yml' line 3: a tab in the indentation".
class Refusal {
 public:
  Refusal(std::string_view text, const char* function, const std::string& path)
      : text_(text), function_(function), path_(path) {}

  [[noreturn]] void at(std::size_t offset, const std::string& what) const {
    const std::size_t end = std::min(offset, text_.size());
    const auto line = 1 + std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(end), '\n');
    check::fail(function_, "path", kSubset, "'" + path_ + "' line " + std::to_string(line) + ": " + what);
  }

 private:
  std::string_view text_;
  const char* function_;
  const std::string& path_;
};

bool is_alpha(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_word(char c) { return is_alpha(c) || is_digit(c); }

// --- every format -----------------------------------------------------------------------------

void check_bytes(std::string_view text, const Refusal& refuse) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == 0) refuse.at(i, "a NUL byte at offset " + std::to_string(i));
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) {
      refuse.at(i, "control byte " + std::to_string(c) + " at offset " + std::to_string(i));
    }
    if (c == '\r' && (i + 1 == text.size() || text[i + 1] != '\n')) refuse.at(i, "a CR not followed by LF");
  }
  const std::size_t base64 = text.find("$base64$");
  if (base64 != std::string_view::npos) refuse.at(base64, "a $base64$ payload (save() writes none)");
}

// --- YAML -------------------------------------------------------------------------------------

// The flow collections ([...] and {...}) of a YAML file, which may span lines.
class YamlFlow {
 public:
  explicit YamlFlow(const Refusal& refuse) : refuse_(refuse) {}

  bool open() const { return !stack_.empty(); }

  // Consumes line[pos...] (pos at '[' or '{' when no collection is open); returns the position
  // after the outermost closing bracket, or line.size() when the collection goes on.
  std::size_t scan(std::string_view line, std::size_t pos, std::size_t line_offset) {
    while (pos < line.size()) {
      const char c = line[pos];
      if (c == ' ' || c == '\t' || c == '\r') {
        ++pos;
        continue;
      }
      Frame* top = stack_.empty() ? nullptr : &stack_.back();
      if (top == nullptr) {
        if (c != '[' && c != '{') refuse_.at(line_offset + pos, "a flow collection must open with [ or {");
        push(c, line_offset + pos);
        ++pos;
        continue;
      }
      if ((c == ']' || c == '}') && (top->state == State::first || top->state == State::after_value)) {
        if ((c == ']') != (top->kind == '[')) refuse_.at(line_offset + pos, "a closing bracket that does not match");
        stack_.pop_back();
        ++pos;
        if (stack_.empty()) return pos;
        stack_.back().state = State::after_value;
        continue;
      }
      if (c == ',') {
        if (top->state != State::after_value) refuse_.at(line_offset + pos, "a comma without a value before it");
        top->state = State::next;
        ++pos;
        continue;
      }
      if (top->state == State::after_value) refuse_.at(line_offset + pos, "a missing comma between flow items");
      if (top->kind == '{' && top->state != State::value) {
        // key ':' then a value
        std::size_t end = pos;
        if (!is_alpha(line[end])) refuse_.at(line_offset + pos, "a flow map key must be a name");
        while (end < line.size() && is_word(line[end])) ++end;
        if (end >= line.size() || line[end] != ':') refuse_.at(line_offset + end, "a flow map key must be followed by ':'");
        top->state = State::value;
        pos = end + 1;
        continue;
      }
      // a value
      if (c == '[' || c == '{') {
        top->state = State::after_value;
        push(c, line_offset + pos);
        ++pos;
        continue;
      }
      if (c == '"') {
        pos = yaml_quoted(line, pos, line_offset, refuse_);
      } else {
        const std::size_t start = pos;
        while (pos < line.size() && (is_word(line[pos]) || line[pos] == '.' || line[pos] == '+' || line[pos] == '-')) ++pos;
        if (pos == start) refuse_.at(line_offset + pos, std::string("an unexpected '") + c + "' in a flow collection");
      }
      top->state = State::after_value;
    }
    return pos;
  }

  // A double-quoted scalar starting at line[pos]; returns the position after its closing quote.
  static std::size_t yaml_quoted(std::string_view line, std::size_t pos, std::size_t line_offset, const Refusal& refuse) {
    for (++pos; pos < line.size(); ++pos) {
      const char c = line[pos];
      if (c == '"') return pos + 1;
      if (c == '\t') refuse.at(line_offset + pos, "a tab inside a quoted string");
      if (c == '\\') {
        const char e = pos + 1 < line.size() ? line[pos + 1] : '\0';
        if (e != '"' && e != '\\' && e != 'n' && e != 'r' && e != 't') {
          refuse.at(line_offset + pos, "an escape other than \\\" \\\\ \\n \\r \\t in a quoted string");
        }
        ++pos;
      }
    }
    refuse.at(line_offset + pos, "a quoted string not closed on its line");
  }

 private:
  enum class State { first, value, next, after_value };
  struct Frame {
    char kind;
    State state;
  };

  void push(char kind, std::size_t offset) {
    if (static_cast<int>(stack_.size()) >= max_storage_depth) {
      refuse_.at(offset, "collections nested deeper than " + std::to_string(max_storage_depth));
    }
    stack_.push_back({kind, State::first});
  }

  const Refusal& refuse_;
  std::vector<Frame> stack_;
};

void check_yaml(std::string_view text, const Refusal& refuse) {
  YamlFlow flow(refuse);
  bool root_seen = false;
  std::size_t offset = 0;
  int line_number = 0;
  while (offset < text.size()) {
    std::size_t end = text.find('\n', offset);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(offset, end - offset);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_number;
    const std::size_t line_offset = offset;
    offset = end + 1;

    if (line_number == 1) {
      if (line != "%YAML:1.0") refuse.at(line_offset, "the first line must be %YAML:1.0");
      continue;
    }
    if (line_number == 2) {
      if (line != "---") refuse.at(line_offset, "the second line must be ---");
      continue;
    }
    std::size_t pos = 0;
    if (flow.open()) {
      pos = flow.scan(line, 0, line_offset);
    } else {
      while (pos < line.size() && line[pos] == ' ') ++pos;
      if (pos < line.size() && line[pos] == '\t') refuse.at(line_offset + pos, "a tab in the indentation");
      if (pos == line.size()) continue;
      if (pos > 4 * max_storage_depth) refuse.at(line_offset, "indentation deeper than " + std::to_string(4 * max_storage_depth));
      const std::string_view rest = line.substr(pos);
      if (rest.substr(0, 3) == "---" || rest.substr(0, 3) == "...") refuse.at(line_offset + pos, "a second document marker");
      // A root collection that starts right of column 0 ends at the first line to its left,
      // where OpenCV's reader then loops forever looking for the next document.
      if (pos > 0 && !root_seen) refuse.at(line_offset, "the root map must start in column 0");
      root_seen = true;
      if (pos == 0 && !is_alpha(rest[0])) refuse.at(line_offset, "a root line must start with a key in column 0");
      int dashes = 0;
      while (pos < line.size() && line[pos] == '-' && (pos + 1 == line.size() || line[pos + 1] == ' ')) {
        if (++dashes > max_storage_depth) refuse.at(line_offset + pos, "sequences nested deeper than " + std::to_string(max_storage_depth));
        ++pos;
        while (pos < line.size() && line[pos] == ' ') ++pos;
      }
      if (pos == line.size()) continue;
      // an optional key
      std::size_t key_end = pos;
      while (key_end < line.size() && is_word(line[key_end])) ++key_end;
      const bool key = is_alpha(line[pos]) && key_end < line.size() && line[key_end] == ':' &&
                       (key_end + 1 == line.size() || line[key_end + 1] == ' ');
      if (dashes == 0 && !key) {
        // a line that is neither "- ..." nor "key: ...": only a flow collection may stand alone
        if (line[pos] != '[' && line[pos] != '{') refuse.at(line_offset + pos, "a line must be '- value', 'key: value' or a flow collection");
      }
      if (key) {
        pos = key_end + 1;
        while (pos < line.size() && line[pos] == ' ') ++pos;
        if (pos == line.size()) continue;
        if (line.substr(pos, 2) == "!!") {
          std::size_t tag_end = pos + 2;
          while (tag_end < line.size() && (is_word(line[tag_end]) || line[tag_end] == '-')) ++tag_end;
          const std::string_view tag = line.substr(pos + 2, tag_end - pos - 2);
          if (tag != "opencv-matrix" && tag != "opencv-nd-matrix") {
            refuse.at(line_offset + pos, "a tag other than !!opencv-matrix and !!opencv-nd-matrix");
          }
          pos = tag_end;
          while (pos < line.size() && line[pos] == ' ') ++pos;
          if (pos == line.size()) continue;
        }
      }
      // the value
      const char c = line[pos];
      if (c == '[' || c == '{') {
        pos = flow.scan(line, pos, line_offset);
      } else if (c == '"') {
        pos = YamlFlow::yaml_quoted(line, pos, line_offset, refuse);
      } else {
        static constexpr std::string_view indicators = "-?:,[]{}#&*!|>'\"%@`";
        if (indicators.find(c) != std::string_view::npos && !(c == '-' && pos + 1 < line.size() && (is_digit(line[pos + 1]) || line[pos + 1] == '.'))) {
          refuse.at(line_offset + pos, std::string("a plain value starting with '") + c + "'");
        }
        for (; pos < line.size(); ++pos) {
          if (line[pos] == ':' || line[pos] == '#' || line[pos] == '\t') {
            refuse.at(line_offset + pos, std::string("a '") + line[pos] + "' inside a plain value");
          }
        }
      }
    }
    while (pos < line.size() && line[pos] == ' ') ++pos;
    if (pos < line.size()) refuse.at(line_offset + pos, "text after the end of a value");
  }
  if (line_number < 2) refuse.at(text.size(), "the file must start with the lines %YAML:1.0 and ---");
  if (flow.open()) refuse.at(text.size(), "a flow collection not closed at the end of the file");
}

// --- XML --------------------------------------------------------------------------------------

void check_xml(std::string_view text, const Refusal& refuse) {
  constexpr std::string_view prolog = "<?xml version=\"1.0\"?>";
  if (text.substr(0, prolog.size()) != prolog) refuse.at(0, "the file must start with <?xml version=\"1.0\"?>");
  std::size_t pos = prolog.size();
  const auto skip_space = [&] {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\n' || text[pos] == '\r' || text[pos] == '\t')) ++pos;
  };
  const auto name = [&]() -> std::string_view {
    const std::size_t start = pos;
    if (pos >= text.size() || !is_alpha(text[pos])) refuse.at(pos, "an element name must start with a letter or '_'");
    while (pos < text.size() && (is_word(text[pos]) || text[pos] == '-' || text[pos] == '.')) ++pos;
    return text.substr(start, pos - start);
  };
  skip_space();
  if (text.substr(pos, 16) != "<opencv_storage>") refuse.at(pos, "the root element must be <opencv_storage>");
  std::vector<std::string_view> open;
  while (true) {
    if (pos >= text.size()) refuse.at(pos, "element <" + std::string(open.empty() ? "opencv_storage" : open.back()) + "> not closed");
    const char c = text[pos];
    if (c == '&') {
      static constexpr std::string_view entities[] = {"&lt;", "&gt;", "&amp;", "&quot;", "&apos;"};
      const bool known = std::any_of(std::begin(entities), std::end(entities),
                                     [&](std::string_view e) { return text.substr(pos, e.size()) == e; });
      if (!known) refuse.at(pos, "an '&' that is not &lt; &gt; &amp; &quot; or &apos;");
      ++pos;
      continue;
    }
    if (c != '<') {
      ++pos;
      continue;
    }
    ++pos;
    if (pos < text.size() && (text[pos] == '!' || text[pos] == '?')) refuse.at(pos, "a comment, CDATA, DOCTYPE or processing instruction");
    if (pos < text.size() && text[pos] == '/') {
      ++pos;
      const std::string_view n = name();
      skip_space();
      if (pos >= text.size() || text[pos] != '>') refuse.at(pos, "an end tag must close with '>'");
      ++pos;
      if (open.empty() || open.back() != n) refuse.at(pos, "end tag </" + std::string(n) + "> does not match the open element");
      open.pop_back();
      if (open.empty()) break;
      continue;
    }
    const std::string_view n = name();
    if (open.empty() && n != "opencv_storage") refuse.at(pos, "the root element must be <opencv_storage>");
    skip_space();
    if (text.substr(pos, 9) == "type_id=\"") {
      pos += 9;
      while (pos < text.size() && (is_word(text[pos]) || text[pos] == '-')) ++pos;
      if (pos >= text.size() || text[pos] != '"') refuse.at(pos, "a type_id value of letters, digits, '_' and '-' in quotes");
      ++pos;
      skip_space();
    }
    if (pos >= text.size() || text[pos] != '>') refuse.at(pos, "a start tag must close with '>' (one type_id attribute at most)");
    ++pos;
    if (static_cast<int>(open.size()) >= max_storage_depth) refuse.at(pos, "elements nested deeper than " + std::to_string(max_storage_depth));
    open.push_back(n);
  }
  skip_space();
  if (pos != text.size()) refuse.at(pos, "text after </opencv_storage>");
}

// --- JSON -------------------------------------------------------------------------------------

class JsonChecker {
 public:
  JsonChecker(std::string_view text, const Refusal& refuse) : text_(text), refuse_(refuse) {}

  void check() {
    space();
    if (peek() != '{') refuse_.at(pos_, "a JSON file must hold one object");
    value(0);
    space();
    if (pos_ != text_.size()) refuse_.at(pos_, "text after the top-level object");
  }

 private:
  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n' || text_[pos_] == '\r' || text_[pos_] == '\t')) ++pos_;
  }
  void expect(char c, const char* what) {
    if (peek() != c) refuse_.at(pos_, what);
    ++pos_;
  }

  void value(int depth) {
    const char c = peek();
    if (c == '{' || c == '[') {
      if (depth >= max_storage_depth) refuse_.at(pos_, "collections nested deeper than " + std::to_string(max_storage_depth));
      const char close = c == '{' ? '}' : ']';
      ++pos_;
      space();
      if (peek() == close) {
        ++pos_;
        return;
      }
      while (true) {
        if (c == '{') {
          string();
          space();
          expect(':', "a ':' after an object key");
          space();
        }
        value(depth + 1);
        space();
        if (peek() == ',') {
          ++pos_;
          space();
          continue;
        }
        expect(close, c == '{' ? "a ',' or '}' after an object member" : "a ',' or ']' after an array element");
        return;
      }
    }
    if (c == '"') return string();
    // OpenCV's emitter spells the non-finite floats .Nan, .Inf and -.Inf (not JSON, but its
    // reader takes them; a loader then refuses them where a value must be finite).
    for (const std::string_view special : {std::string_view(".Nan"), std::string_view(".Inf"), std::string_view("-.Inf")}) {
      if (text_.substr(pos_, special.size()) == special) {
        pos_ += special.size();
        return;
      }
    }
    if (c == '-' || is_digit(c)) return number();
    refuse_.at(pos_, std::string("a string, number, array or object, not '") + (c == '\0' ? std::string("end of file") : std::string(1, c)) + "'");
  }

  void string() {
    expect('"', "a quoted string");
    while (true) {
      if (pos_ >= text_.size()) refuse_.at(pos_, "a string not closed");
      const char c = text_[pos_++];
      if (c == '"') return;
      if (static_cast<unsigned char>(c) < 0x20) refuse_.at(pos_ - 1, "a control character inside a string");
      if (c == '\\') {
        const char e = peek();
        if (e != '"' && e != '\\' && e != '/' && e != 'b' && e != 'f' && e != 'n' && e != 'r' && e != 't') {
          refuse_.at(pos_, "an escape other than \\\" \\\\ \\/ \\b \\f \\n \\r \\t");
        }
        ++pos_;
      }
    }
  }

  // -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
  void number() {
    const auto digits = [&] {
      const std::size_t start = pos_;
      while (is_digit(peek())) ++pos_;
      if (pos_ == start) refuse_.at(pos_, "a digit in a number");
    };
    if (peek() == '-') ++pos_;
    if (peek() == '0') {
      ++pos_;
    } else {
      digits();
    }
    if (peek() == '.') {
      ++pos_;
      digits();
    }
    if (peek() == 'e' || peek() == 'E') {
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      digits();
    }
  }

  std::string_view text_;
  const Refusal& refuse_;
  std::size_t pos_ = 0;
};

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && std::string_view(s).substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

void check_text(std::string_view text, const char* function, const std::string& path_text) {
  const Refusal refuse(text, function, path_text);
  if (text.empty()) refuse.at(0, "the file is empty");
  check_bytes(text, refuse);
  if (text.substr(0, 5) == "<?xml") {
    check_xml(text, refuse);
  } else if (text.substr(0, 5) == "%YAML") {
    check_yaml(text, refuse);
  } else if (text[0] == '{') {
    JsonChecker(text, refuse).check();
  } else {
    refuse.at(0, "the file must start with <?xml, %YAML or {");
  }
}

void open_for_reading(cv::FileStorage& fs, const std::string& path, const char* function) {
  constexpr const char* kinds = "must name a readable .yml, .yaml, .json or .xml file";
  std::ifstream in(path, std::ios::binary);
  if (!in) check::fail(function, "path", kinds, "'" + path + "'");
  const bool compressed = ends_with(path, ".gz");
  std::string text;
  if (!compressed) {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) check::fail(function, "path", kinds, "'" + path + "' (read error)");
    check_text(text, function, path);
  }
  try {
    // Plain text is parsed from the bytes just checked, so the file cannot change in between.
    if (compressed) {
      fs.open(path, cv::FileStorage::READ);
    } else {
      fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    }
  } catch (const cv::Exception& e) {
    check::fail(function, "path", "must name a well-formed file", "'" + path + "' (" + e.what() + ")");
  } catch (const std::length_error& e) {
    check::fail(function, "path", "must name a well-formed file", "'" + path + "' (" + e.what() + ")");
  }
  if (!fs.isOpened()) check::fail(function, "path", kinds, "'" + path + "'");
}

void open_for_writing(cv::FileStorage& fs, const std::string& path, const char* function) {
  constexpr const char* kinds = "must name a writable .yml, .yaml, .json or .xml file (optionally + .gz)";
  // Checked with an ofstream first, so that OpenCV logs nothing for an unwritable path.
  if (!std::ofstream(path, std::ios::binary | std::ios::app)) check::fail(function, "path", kinds, "'" + path + "'");
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception& e) {
    check::fail(function, "path", kinds, "'" + path + "' (" + e.what() + ")");
  }
  if (!fs.isOpened()) check::fail(function, "path", kinds, "'" + path + "'");
}

std::string node_kind(const cv::FileNode& node) {
  if (node.empty()) return "none";
  if (node.isInt()) return "an integer";
  if (node.isReal()) return "a real";
  if (node.isString()) return "a string";
  if (node.isSeq()) return "a sequence";
  if (node.isMap()) return "a map";
  return "another node";
}

void check_header(const cv::FileStorage& fs, const char* format, int version, const char* function) {
  const cv::FileNode f = fs["format"];
  if (!f.isString() || f.string() != format) {
    check::fail(function, "format", std::string("must be '") + format + "'", f.isString() ? "'" + f.string() + "'" : node_kind(f));
  }
  const cv::FileNode v = fs["version"];
  if (!v.isInt()) check::fail(function, "version", "must be an integer", node_kind(v));
  if (static_cast<int>(v) != version) {
    check::fail(function, "version", "must be " + std::to_string(version), std::to_string(static_cast<int>(v)));
  }
}

}  // namespace sensorimotor::detail::storage
