// xml_scan: the small XML tag scanner of read_vtu, enough for what VTK and
// meshio write: the declaration, comments, elements with quoted attributes,
// text. Entities are not expanded (VTU attribute values and numbers need
// none); text between tags is left to the caller, by offsets.
//
// XmlScanner(bytes, name): scans `bytes` (the file `name`, for messages);
//   both must outlive it, as must the views in the tags it returns.
// next_tag(t): the next start, end or empty-element tag at or after pos(),
//   comments and <?...>/<!...> declarations skipped; false at the end of the
//   bytes. Throws hexframe::Error "name:line N: cause" for a tag without a
//   name, a malformed attribute (name="value" or name='value'), attributes in
//   a closing tag, and "the file ends inside ... (is it truncated?)" for a
//   tag, comment, declaration or attribute value cut by the end of the file.
// line_at(off): the 1-based line of byte `off`; counted on from the last
//   query, so increasing offsets cost O(bytes) in all.
// err(off, cause), truncated(off, what): the errors above at byte `off`.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "hexframe/util/error.h"

namespace hexframe {

// XML white space.
inline bool xml_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// `t` in double quotes, cut to 40 characters with "..." for messages.
std::string xml_quoted(std::string_view t);

struct XmlAttr {
  std::string_view name, value;
  std::size_t value_offset = 0;
};

struct XmlTag {
  std::string_view name;
  std::vector<XmlAttr> attrs;
  bool closing = false, self_closing = false;
  std::size_t begin = 0, end = 0;  // '<' .. one past '>'
  const XmlAttr* attr(std::string_view n) const {
    for (const XmlAttr& a : attrs)
      if (a.name == n) return &a;
    return nullptr;
  }
};

class XmlScanner {
 public:
  XmlScanner(const std::string& bytes, const std::string& name) : b_(bytes), name_(name) {}

  bool next_tag(XmlTag& t);
  std::size_t pos() const { return pos_; }
  long line_at(std::size_t off);
  Error err(std::size_t off, const std::string& cause) { return error_at_line(name_, line_at(off), cause); }
  [[noreturn]] void truncated(std::size_t off, const std::string& what) {
    throw err(off, "the file ends inside " + what + " (is it truncated?)");
  }

 private:
  bool skip_markup(std::size_t lt);
  void read_tag(std::size_t lt, XmlTag& t);
  std::size_t read_attr(std::size_t lt, std::size_t i, XmlTag& t);

  const std::string& b_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_off_ = 0;
  long line_no_ = 1;
};

}  // namespace hexframe
