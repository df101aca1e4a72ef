// A line-aware cursor over an in-memory text buffer for the OBJ, OFF, PLY-ASCII and STL-ASCII
// readers (internal). Numbers are parsed with std::from_chars: locale-free and exact.
#pragma once
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "pnsimp/errors.h"
#include "util/progress_check.h"

namespace pnsimp::io {

class TextCursor {
public:
    /// `progress`, if set, is called with the fraction of the text passed every 65,536 lines
    /// (some 20 ms of parsing): a cancel point of a long read.
    TextCursor(std::string_view text, std::string source, const std::function<bool(double)>* progress = nullptr)
        : s_(text), source_(std::move(source)), progress_(progress && *progress ? progress : nullptr) {}
    /// Over one piece of a longer text read piece by piece: `text` starts at line `first_line`
    /// and at byte `before` of the `total` bytes, which the line numbers and the progress count.
    TextCursor(std::string_view text, std::string source, const std::function<bool(double)>* progress,
               std::size_t first_line, std::size_t before, std::size_t total)
        : TextCursor(text, std::move(source), progress) {
        line_ = first_line, before_ = before, total_ = total;
    }

    bool at_end() const { return pos_ >= s_.size(); }
    std::size_t line() const { return line_; }
    const std::string& source() const { return source_; }

    /// Skips spaces and tabs (not newlines).
    void skip_blanks() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r')) ++pos_;
    }
    /// Skips all whitespace including newlines, and '#' comments when `comments` is set.
    void skip_space(bool comments) {
        while (pos_ < s_.size()) {
            const char c = s_[pos_];
            if (c == '\n') {
                ++pos_;
                next_line();
            } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
                ++pos_;
            } else if (comments && c == '#') {
                skip_line();
            } else {
                break;
            }
        }
    }
    bool at_line_end() {
        skip_blanks();
        return pos_ >= s_.size() || s_[pos_] == '\n' || s_[pos_] == '#';
    }
    /// Moves past the next newline.
    void skip_line() {
        while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
        if (pos_ < s_.size()) {
            ++pos_;
            next_line();
        }
    }
    /// The next blank-separated token on this line (empty at line end).
    std::string_view token() {
        skip_blanks();
        const std::size_t b = pos_;
        while (pos_ < s_.size() && !is_space(s_[pos_])) ++pos_;
        return s_.substr(b, pos_ - b);
    }
    /// Next token anywhere (crossing newlines), skipping comments when asked.
    std::string_view any_token(bool comments) {
        skip_space(comments);
        return token();
    }

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(ErrorKind::Parse, source_ + ": line " + std::to_string(line_) + ": " + what);
    }

    static bool parse_double(std::string_view t, double& out) {
        if (!t.empty() && t[0] == '+') t.remove_prefix(1);
        if (t.empty()) return false;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
        return r.ec == std::errc() && r.ptr == t.data() + t.size();
    }
    static bool parse_int(std::string_view t, long long& out) {
        if (!t.empty() && t[0] == '+') t.remove_prefix(1);
        if (t.empty()) return false;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
        return r.ec == std::errc() && r.ptr == t.data() + t.size();
    }
    /// A number token that must be present and well-formed (NaN/Inf accepted here, refused by
    /// validate() with the vertex number).
    double number(const char* what) {
        const std::string_view t = token();
        double d;
        if (t.empty()) fail(std::string("expected ") + what + ", found end of line");
        if (!parse_double(t, d)) fail(std::string("expected ") + what + ", found '" + std::string(t.substr(0, 40)) + "'");
        return d;
    }
    long long integer(const char* what, bool cross_lines = false, bool comments = false) {
        const std::string_view t = cross_lines ? any_token(comments) : token();
        long long v;
        if (t.empty()) fail(std::string("expected ") + what + (at_end() ? ", file ends here" : ", found end of line"));
        if (!parse_int(t, v)) fail(std::string("expected ") + what + ", found '" + std::string(t.substr(0, 40)) + "'");
        return v;
    }
    std::size_t offset() const { return pos_; }
    std::size_t remaining() const { return s_.size() - pos_; }

private:
    void next_line() {
        if (is_checkpoint_item(line_++) && progress_)
            report_progress(*progress_, double(before_ + pos_) / double(total_ ? total_ : s_.size()), "reading");
    }
    static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
    std::string_view s_;
    std::string source_;
    std::size_t pos_ = 0, line_ = 1;
    std::size_t before_ = 0, total_ = 0;  // a piece's place in the whole text (total 0: the text is whole)
    const std::function<bool(double)>* progress_;
};

}  // namespace pnsimp::io
